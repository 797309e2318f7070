"""``assist eval``: success rates over many randomized scenes, on dask.distributed.

- :mod:`.distributions` — the task's scene distribution (``config/distributions/<task>.yaml``
  of assist_common), loaded and checked against the task's schema; :mod:`.specs` — its
  sampling specs; :mod:`.feeding_hands` — feeding's hands in the way; :mod:`.vary` —
  ``--set`` / ``--vary`` on the command line;
- :mod:`.trials` — a distribution and a seed into trials: trial i of seed s is the same scene on any machine and in any batch;
- :mod:`.worker` — what a Dask worker runs: a batch of trials through the task's
  ``simulate(params)`` (the same core as ``assist sim``), one table row per trial;
- :mod:`.runner` — the engine: a ``LocalCluster`` (processes) or an existing scheduler,
  progress while it runs, rows gathered in trial order;
- :mod:`.arm_check` — the arm in a feeding or dressing trial (ik_node's tracker over the
  trace, :mod:`assist_robot.arm_replay`), :mod:`.contacts` — contacts, robot- or
  person-caused, :mod:`.causes` — one failure cause per failed trial, solvable scenes;
- :mod:`.stats` — Wilson intervals and rates per bin; :mod:`.table` — the CSV table and its
  summary; :mod:`.curves` — PNG curves and their Markdown; :mod:`.graph_check` — a sample
  through ``assist run`` beside the sim; :mod:`.command` — the subcommand;
  :mod:`.report` — the ``assist report`` section.
"""
