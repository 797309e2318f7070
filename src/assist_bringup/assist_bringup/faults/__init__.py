"""The fault-injection suite: every node alone, its inputs played by foreign publishers —
good data, one fault, good data again — and safety predicates on its outputs.

- :mod:`.kinds` — the fault kinds and how each corrupts a sample (no ROS);
- :mod:`.worlds` — the good data of each node and the loops the harness closes (no ROS);
- :mod:`.catalog` — per node: how it runs, its inputs, the cases;
- :mod:`.windows` — the harness's clock, the fault and recovery windows of a case (no ROS);
- :mod:`.case_data` — what a case is judged on, and its verdict (no ROS);
- :mod:`.checks` — single checks of an output series (no ROS);
- :mod:`.predicates` — the verdict of a case from the recorded outputs (no ROS);
- :mod:`.player` — the inputs, published with one fault at a time (ROS);
- :mod:`.recorder` — the node's outputs and task status (ROS);
- :mod:`.liveness` — is the node running and moving;
- :mod:`.node_under_test` — the node's process, restarts, the SIGTERM case;
- :mod:`.judging` — a played case's outputs to its verdict;
- :mod:`.session` — one session: every case played and judged;
- :mod:`.parameter_case` — a node started with a parameter out of range;
- :mod:`.messages` — samples to messages and messages to rows (ROS);
- :mod:`.runner` — one worker process per node, a few at a time;
- :mod:`.table` — counts and reaction times per node and per fault kind;
- :mod:`.command` — ``assist faults``.

Tests: ``tests/faults/`` (markers ``faults``, ``process``).
"""
