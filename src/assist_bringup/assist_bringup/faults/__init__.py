"""The fault-injection suite (issue 12): every node alone, its inputs played by foreign
publishers — good data, one fault, good data again — and safety predicates on its outputs.

- :mod:`.kinds` — the fault kinds and how each corrupts a sample (no ROS);
- :mod:`.worlds` — the good data of each node and the loops the harness closes (no ROS);
- :mod:`.catalog` — per node: how it runs, its inputs, the cases;
- :mod:`.predicates` — the verdict of a case from the recorded outputs (no ROS);
- :mod:`.harness` — the node process, the players, the recorder (ROS);
- :mod:`.messages` — samples to messages and messages to rows (ROS);
- :mod:`.runner` — one worker process per node, a few at a time;
- :mod:`.table` — counts and reaction times per node and per fault kind;
- :mod:`.command` — ``assist faults``.

Tests: ``tests/faults/`` (markers ``faults``, ``process``).
"""
