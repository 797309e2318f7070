"""Scenario parameters as ROS 2 parameters.

:func:`declare_scenario` declares ``scenario`` (string) and every dotted key of
the task's parameter model, typed, with its range and description, defaulting
to the scenario's values; then reads them back (so ``--ros-args -p K:=V`` or a
``--params-file`` override them) and validates the whole set with the task's
model. A bad value stops the node at start with a message naming the key.
Nested lists (dropout windows, path legs) and optional values (null) are
string parameters holding YAML.
"""
from __future__ import annotations

from typing import Any

import annotated_types
import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from pydantic import BaseModel

from .params.registry import SCENARIOS, MODELS, ParamError, Scenario, load_scenario, scenario_tree, _walk


def _field_info(model: type[BaseModel], dotted: str):
    info = None
    for part in dotted.split('.'):
        info = model.model_fields[part]
        ann = info.annotation
        model = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        if model is None:
            break
    return info


def _bounds(info) -> tuple[Any, Any]:
    lo = hi = None
    for m in (info.metadata if info else []):
        if isinstance(m, (annotated_types.Ge, annotated_types.Gt)):
            lo = getattr(m, 'ge', None) if isinstance(m, annotated_types.Ge) else m.gt
        if isinstance(m, (annotated_types.Le, annotated_types.Lt)):
            hi = getattr(m, 'le', None) if isinstance(m, annotated_types.Le) else m.lt
    return lo, hi


def _ros_value(value: Any) -> tuple[Any, int]:
    """The ROS parameter value and type for a scenario value."""
    if isinstance(value, bool):
        return value, ParameterType.PARAMETER_BOOL
    if isinstance(value, int):
        return value, ParameterType.PARAMETER_INTEGER
    if isinstance(value, float):
        return value, ParameterType.PARAMETER_DOUBLE
    if isinstance(value, str):
        return value, ParameterType.PARAMETER_STRING
    if isinstance(value, list) and value and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        return [float(v) for v in value], ParameterType.PARAMETER_DOUBLE_ARRAY
    return yaml.safe_dump(value, default_flow_style=True).strip(), ParameterType.PARAMETER_STRING


def declare_scenario(node, task: str) -> Scenario:
    """Declare and load the node's scenario parameters (see module doc)."""
    scen_desc = ParameterDescriptor(description=f'{task} scenario: ' + ', '.join(SCENARIOS[task]),
                                    read_only=True)
    name = node.declare_parameter('scenario', SCENARIOS[task][0], scen_desc).value
    try:
        tree = scenario_tree(task, name)
    except ParamError as exc:
        raise SystemExit(f'[{node.get_name()}] {exc}') from None
    model = MODELS[task]
    as_yaml: set[str] = set()
    defaults: dict[str, Any] = {}
    for dotted, value in _walk(tree):
        ros_value, ptype = _ros_value(value)
        if ptype == ParameterType.PARAMETER_STRING and not isinstance(value, str):
            as_yaml.add(dotted)
        info = _field_info(model, dotted)
        desc = ParameterDescriptor(type=ptype, read_only=True,
                                   description=(info.description or '') if info else '')
        lo, hi = _bounds(info)
        if ptype == ParameterType.PARAMETER_DOUBLE and (lo is not None or hi is not None):
            desc.floating_point_range = [FloatingPointRange(
                from_value=float(lo if lo is not None else -1e300),
                to_value=float(hi if hi is not None else 1e300), step=0.0)]
        elif ptype == ParameterType.PARAMETER_INTEGER and (lo is not None or hi is not None):
            desc.integer_range = [IntegerRange(from_value=int(lo if lo is not None else -2**62),
                                               to_value=int(hi if hi is not None else 2**62), step=0)]
        defaults[dotted] = ros_value
        try:
            node.declare_parameter(dotted, ros_value, desc)
        except Exception as exc:  # rclpy raises on a type or range violation
            raise SystemExit(f'[{node.get_name()}] parameter {dotted}: {exc}') from None
    overrides = {}
    for dotted, default in defaults.items():
        value = node.get_parameter(dotted).value
        if value != default:
            overrides[dotted] = yaml.safe_load(value) if dotted in as_yaml else (
                list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else value)
    try:
        return load_scenario(task, name, overrides)
    except ParamError as exc:
        raise SystemExit(f'[{node.get_name()}] {exc}') from None


def declare_task_and_scenario(node, default_task: str = 'feeding') -> Scenario:
    """For nodes that serve every task (ik_node, ur_mock, recorder): the task is the
    scenario's task; without ``scenario`` the default task's first scenario."""
    from .params.registry import task_of
    raw = node.declare_parameter('scenario', SCENARIOS[default_task][0],
                                 ParameterDescriptor(description='any contract scenario')).value
    try:
        task = task_of(raw)
    except ParamError as exc:
        raise SystemExit(f'[{node.get_name()}] {exc}') from None
    node.undeclare_parameter('scenario')
    return declare_scenario(node, task)
