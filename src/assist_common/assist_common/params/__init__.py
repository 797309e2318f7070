"""Typed scenario parameters: one pydantic model per task, validated in one place.

Every task has a complete defaults file (``config/tasks/<task>.yaml``, every key
present) and one override file per scenario (``config/scenarios/<task>/<name>.yaml``).
:func:`assist_common.params.registry.load_scenario` merges defaults, scenario and
``--set`` overrides and validates the result against the task's model.
"""
