"""``assist report``: one Markdown section per module, with its figures (matplotlib, PNG).

Each module has ``write_section(out_dir: Path) -> str`` and recomputes its numbers with the
algorithm packages' simulations (no ROS); the algorithm packages themselves plot nothing.

- :mod:`.planner` — feeding and dressing beside the thesis's tables, field profiles, Δt
  convergence; :mod:`.planner_latency` — the latency study (and its graph runs, read from
  ``data/planner_graph_runs.yaml``);
- :mod:`.transport` — the hand estimator (transport);
- :mod:`.glass` — the glass MPC;
- :mod:`.robot` — placement and the arm's IK;
- :mod:`.graph_runs` — the graphs' figures beside the sim's.

The order of the sections is ``assist_bringup.cli.REPORT_SECTIONS`` (the eval section,
:mod:`assist_bringup.eval.report`, closes it).
"""
