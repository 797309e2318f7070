"""The task status every node reports on ``/diagnostics`` (no ROS).

A :class:`TaskStatus` is a :class:`TaskState` with a reason and fixed keys; it goes into a
``diagnostic_msgs/DiagnosticStatus`` as key/value pairs (:meth:`TaskStatus.key_values`)
and comes back from one with :meth:`TaskStatus.from_key_values`, so ``assist run``, the
tests and any outside tool read the state, never words inside a message.

Fixed keys, always present and in this order: ``state``, ``reason``, ``t`` (task time,
s; empty before the start), ``rejected_inputs`` (count since start); then the node's own.
States: ``waiting`` (before the start), ``running``, ``holding`` (an input is missing or
refused: the controller stands still), ``blocked`` (the inputs are fine but the task's goal
is not reachable now, e.g. a hand over the feeding goal: the controller holds safely and
says why in ``reason``; it resumes by itself; a run blocked until its time limit ends
``failed``), ``stopped`` (an operator stopped the graph on ``/assist/stop``: the controller
holds until its ``~/resume`` service is called), ``infeasible`` (known at the start: the task
cannot be done as asked within the controller's own limits, e.g. a glass so full that its
move cannot fit the time limit without risking a spill; the controller goes on within its
limits, slower than asked, and says why in ``reason``), ``done``, ``failed``.
Level: OK for waiting, running and done; WARN for holding, blocked, stopped and infeasible;
ERROR for failed.
"""
from __future__ import annotations

import enum
import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

OK, WARN, ERROR = 0, 1, 2
FIXED_KEYS = ('state', 'reason', 't', 'rejected_inputs')


class TaskState(str, enum.Enum):
    WAITING = 'waiting'
    RUNNING = 'running'
    HOLDING = 'holding'
    BLOCKED = 'blocked'
    STOPPED = 'stopped'
    INFEASIBLE = 'infeasible'
    DONE = 'done'
    FAILED = 'failed'

    @property
    def terminal(self) -> bool:
        return self in (TaskState.DONE, TaskState.FAILED)

    @property
    def level(self) -> int:
        return {TaskState.HOLDING: WARN, TaskState.BLOCKED: WARN, TaskState.STOPPED: WARN,
                TaskState.INFEASIBLE: WARN,
                TaskState.FAILED: ERROR}.get(self, OK)


def format_value(v: Any) -> str:
    """A diagnostic value as text: floats round-trip (repr), bools and None as JSON."""
    if isinstance(v, bool) or v is None:
        return json.dumps(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else json.dumps(None)
    return str(v)


def parse_value(text: str) -> Any:
    """The inverse of :func:`format_value` for numbers, bools and null; else the text."""
    try:
        return json.loads(text)
    except (ValueError, TypeError):
        return text


@dataclass(frozen=True)
class TaskStatus:
    state: TaskState
    reason: str = ''
    t: float | None = None
    rejected_inputs: int = 0
    values: Mapping[str, Any] = field(default_factory=dict)

    @property
    def level(self) -> int:
        return self.state.level

    @property
    def message(self) -> str:
        return self.reason or self.state.value

    def key_values(self) -> list[tuple[str, str]]:
        out = [('state', self.state.value), ('reason', self.reason),
               ('t', '' if self.t is None else format_value(float(self.t))),
               ('rejected_inputs', str(int(self.rejected_inputs)))]
        out += [(k, format_value(v)) for k, v in self.values.items() if k not in FIXED_KEYS]
        return out

    @classmethod
    def from_key_values(cls, kv: Mapping[str, str]) -> 'TaskStatus | None':
        """None when ``kv`` is not a task status (no or unknown ``state``, or a
        ``rejected_inputs`` that is not a count: another tool's status with a ``state`` key)."""
        try:
            state = TaskState(kv.get('state', ''))
        except ValueError:
            return None
        t = parse_value(kv.get('t', ''))
        rejected = parse_value(kv.get('rejected_inputs', '0'))
        if rejected is None:
            rejected = 0
        if isinstance(rejected, bool) or not isinstance(rejected, (int, float)) or not math.isfinite(rejected):
            return None
        return cls(state=state, reason=kv.get('reason', ''),
                   t=float(t) if isinstance(t, (int, float)) and not isinstance(t, bool) else None,
                   rejected_inputs=int(rejected),
                   values={k: parse_value(v) for k, v in kv.items() if k not in FIXED_KEYS})
