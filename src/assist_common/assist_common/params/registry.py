"""Load, merge and validate scenario parameters: the single entry point.

``load_scenario(task, name, overrides)`` reads the task defaults (every key
present), applies the scenario file (overrides only), then ``--set`` overrides
(dotted keys, YAML values), and validates the result with the task's model.
Every failure raises :class:`ParamError` naming the file and the key.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

import yaml
from pydantic import BaseModel, ValidationError

from .dressing import DressingParams
from .feeding import FeedingParams
from .glass import GlassParams
from .transport import TransportParams

#: Contract order of tasks and scenarios (shared/reference/contract.md).
SCENARIOS: dict[str, tuple[str, ...]] = {
    'feeding': ('no_obstacles', 'hand_near_A', 'hand_on_AB', 'hand_near_B', 'hand_critical',
                'two_hands', 'moving_hand_f1', 'moving_hand_f2', 'moving_hand_f3',
                'moving_hand_f4'),
    'dressing': ('static_0', 'static_45', 'static_90', 'dynamic_a0', 'dynamic_a0.5',
                 'dynamic_a1', 'dynamic_a1.39', 'dynamic_a1.5'),
    'transport': ('direct_ideal', 'kf_ideal_dropout', 'direct_tremor', 'tremor_q0.01_r1',
                  'tremor_q0.1_r10', 'tremor_q1_r100', 'tremor_q0.01_r100'),
    'glass': ('step', 'fast', 'slow'),
}

MODELS: dict[str, type[BaseModel]] = {
    'feeding': FeedingParams,
    'dressing': DressingParams,
    'transport': TransportParams,
    'glass': GlassParams,
}


class ParamError(ValueError):
    """A parameter problem, with where it came from (file or --set) and the key."""

    def __init__(self, source: str, key: str, message: str):
        self.source, self.key, self.message = source, key, message
        super().__init__(f'{source}: {key}: {message}' if key else f'{source}: {message}')

    def __reduce__(self):
        # rebuilt from its three arguments (a worker's error crosses a process boundary)
        return (type(self), (self.source, self.key, self.message))


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: its task, name and typed parameters."""

    task: str
    name: str
    params: Any  # the task's pydantic model instance


def config_dir() -> Path:
    """Folder holding ``tasks/<task>.yaml`` and ``scenarios/<task>/<name>.yaml``."""
    return Path(str(resources.files('assist_common'))) / 'config'


def task_of(scenario: str) -> str:
    """The task a scenario name belongs to (names are unique across tasks)."""
    for task, names in SCENARIOS.items():
        if scenario in names:
            return task
    raise ParamError('--scenario', '', f'unknown scenario {scenario!r}; valid: '
                     + ', '.join(n for ns in SCENARIOS.values() for n in ns))


def check_task(task: str) -> None:
    if task not in SCENARIOS:
        raise ParamError('TASK', '', f'unknown task {task!r}; valid: ' + ', '.join(SCENARIOS))


def _read_yaml(path: Path) -> dict:
    try:
        data = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ParamError(str(path), '', 'file not found') from None
    except yaml.YAMLError as exc:
        raise ParamError(str(path), '', f'not valid YAML: {exc}') from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ParamError(str(path), '', 'top level must be a mapping')
    return data


def _walk(tree: Mapping, prefix: str = ''):
    for key, value in tree.items():
        dotted = f'{prefix}{key}'
        if isinstance(value, Mapping):
            yield from _walk(value, dotted + '.')
        else:
            yield dotted, value


def dotted_parent(tree: dict, dotted: str, source: str, unknown: str = 'unknown key',
                  not_group: str = '(not a mapping)') -> tuple[dict, str]:
    """(the mapping holding the last part of ``dotted``, that part): every part of the key
    must exist in ``tree``, else a ParamError ``"{unknown} 'a.b'; valid here: ..."`` naming the
    first missing prefix and the keys beside it (``not_group`` where a value stands instead)."""
    node = tree
    parts = dotted.split('.')
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            valid = ', '.join(sorted(node)) if isinstance(node, dict) else not_group
            raise ParamError(source, dotted, f'{unknown} {".".join(parts[:i + 1])!r}; '
                             f'valid here: {valid}')
        if i < len(parts) - 1:
            node = node[part]
    return node, parts[-1]


def _set_dotted(tree: dict, dotted: str, value: Any, source: str) -> None:
    """Replace the value at ``dotted`` in ``tree``; the key must already exist."""
    node, part = dotted_parent(tree, dotted, source)
    old = node[part]
    if isinstance(old, dict) and not isinstance(value, dict):
        raise ParamError(source, dotted, 'is a group of parameters; set one of: '
                         + ', '.join(sorted(old)))
    node[part] = _merge(old, value, source, dotted) if isinstance(old, dict) else value


def _merge(base: dict, override: Mapping, source: str, prefix: str = '') -> dict:
    out = copy.deepcopy(base)
    for dotted, value in _walk(override, prefix + '.' if prefix else ''):
        _set_dotted(out, dotted, value, source)
    return out


def _find_nonfinite(tree: Mapping, source: str) -> None:
    def visit(value, dotted):
        if isinstance(value, float) and not math.isfinite(value):
            raise ParamError(source, dotted, f'must be a finite number, got {value}')
        if isinstance(value, list):
            for v in value:
                visit(v, dotted)
    for dotted, value in _walk(tree):
        visit(value, dotted)


def _validate(task: str, tree: dict, source: str) -> Any:
    try:
        return MODELS[task].model_validate(tree)
    except ValidationError as exc:
        err = exc.errors()[0]
        key = '.'.join(str(p) for p in err['loc'])
        msg = err['msg'].removeprefix('Value error, ')
        if err['type'] == 'missing':
            msg = 'missing key'
        elif err['type'] == 'extra_forbidden':
            msg = 'unknown key'
        elif err['loc'] and err['type'] != 'value_error':
            msg = f"{msg} (got {err.get('input')!r})"
        raise ParamError(source, key, msg) from None


def parse_set(items: list[str]) -> dict[str, Any]:
    """Parse ``--set K=V`` items (V is YAML) into ``{dotted_key: value}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, raw = item.partition('=')
        key = key.strip()
        if not sep or not key:
            raise ParamError('--set', item, 'expected KEY=VALUE')
        try:
            out[key] = yaml.safe_load(raw)
        except yaml.YAMLError as exc:
            raise ParamError('--set', key, f'value is not valid YAML: {exc}') from None
    return out


def task_defaults(task: str) -> dict:
    """The task's complete defaults tree, validated as-is (every key present)."""
    check_task(task)
    path = config_dir() / 'tasks' / f'{task}.yaml'
    tree = _read_yaml(path)
    _find_nonfinite(tree, str(path))
    _validate(task, tree, str(path))
    return tree


def scenario_tree(task: str, name: str, overrides: Mapping[str, Any] | None = None) -> dict:
    """Merged, unvalidated tree: defaults <- scenario file <- overrides."""
    check_task(task)
    if name not in SCENARIOS[task]:
        raise ParamError('--scenario', '', f'unknown {task} scenario {name!r}; valid: '
                         + ', '.join(SCENARIOS[task]))
    tree = task_defaults(task)
    path = config_dir() / 'scenarios' / task / f'{name}.yaml'
    tree = _merge(tree, _read_yaml(path), str(path))
    _find_nonfinite(tree, str(path))
    for key, value in (overrides or {}).items():
        _set_dotted(tree, key, value, '--set')
    _find_nonfinite(tree, '--set')
    return tree


def load_scenario(task: str, name: str, overrides: Mapping[str, Any] | None = None) -> Scenario:
    """Validated parameters of one scenario; raises :class:`ParamError`."""
    tree = scenario_tree(task, name, overrides)
    source = f'scenario {task}/{name}' + (' with --set' if overrides else '')
    return Scenario(task, name, _validate(task, tree, source))


def flatten(params: BaseModel) -> dict[str, Any]:
    """``{dotted_key: value}`` of a model, for ROS parameters and reports."""
    return dict(_walk(params.model_dump()))
