"""What one fault case is judged on, and its verdict (no ROS).

- :class:`Series`: the messages of one output (receive times, header stamps, values);
- :class:`Diag`: the node's task status over time;
- :class:`Window`: the case's times (``t_fault``, ``t_w``, ``t_end``, ``t_stop``, see
  :mod:`.predicates`) and what its policy asks for (hold, report);
- :class:`CaseData`: all of it for one case, with the limits the predicates check;
- :class:`Verdict`: the predicates' result (unsafe checks, crash, report, hold, resume,
  reaction times).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

@dataclass
class Series:
    """Messages of one output: receive times ``t`` (n,), header stamps ``stamp`` (n,) (NaN
    when none) and values ``v`` (n, k)."""

    t: np.ndarray
    stamp: np.ndarray
    v: np.ndarray

    @classmethod
    def empty(cls, k: int) -> 'Series':
        return cls(np.zeros(0), np.zeros(0), np.zeros((0, k)))

    @classmethod
    def of(cls, rows: list[tuple], k: int) -> 'Series':
        if not rows:
            return cls.empty(k)
        t = np.array([r[0] for r in rows], float)
        st = np.array([np.nan if r[1] is None else r[1] for r in rows], float)
        v = np.array([np.resize(np.asarray(r[2], float), k) if len(r[2]) else np.full(k, np.nan)
                      for r in rows], float).reshape(len(rows), k)
        return cls(t, st, v)

    def between(self, a: float, b: float) -> 'Series':
        m = (self.t >= a) & (self.t <= b)
        return Series(self.t[m], self.stamp[m], self.v[m])

    def last_before(self, t: float) -> np.ndarray | None:
        i = int(np.searchsorted(self.t, t, side='right')) - 1
        return self.v[i] if i >= 0 else None

    def __len__(self) -> int:
        return len(self.t)


@dataclass
class Diag:
    """The node's task status over time: state (str or None when not a task status),
    reason, rejected_inputs (NaN when absent)."""

    t: np.ndarray
    state: list
    reason: list
    rejected: np.ndarray

    @classmethod
    def of(cls, rows: list[tuple]) -> 'Diag':
        return cls(np.array([r[0] for r in rows], float), [r[1] for r in rows], [r[2] for r in rows],
                   np.array([np.nan if r[3] is None else r[3] for r in rows], float))


@dataclass
class Window:
    t_fault: float
    t_w: float
    t_end: float
    t_stop: float
    hold: bool          # the policy asks for a hold (and a resume)
    report: bool        # the policy asks for a report in /diagnostics
    t_begin: float | None = None   # outputs judged from here (default t_fault − SPAN_BEFORE_S)


@dataclass
class Verdict:
    unsafe: list[str] = field(default_factory=list)
    crash: bool = False
    reported: bool | None = None
    held: bool | None = None
    resumed: bool | None = None
    reaction_hold_s: float | None = None
    reaction_diag_s: float | None = None
    resume_s: float | None = None
    figures: dict[str, Any] = field(default_factory=dict)

    @property
    def unreported(self) -> bool:
        return self.reported is False

    def as_dict(self) -> dict:
        d = asdict(self)
        d['unreported'] = self.unreported
        return d



@dataclass
class CaseData:
    judge: str
    window: Window
    series: dict[str, Series]
    diag: Diag
    alive: bool
    period_s: float
    person: dict[str, np.ndarray] = field(default_factory=dict)
    joint_lower: np.ndarray | None = None
    joint_upper: np.ndarray | None = None
    joint_vmax: np.ndarray | None = None
    theta_max: float | None = None
    good_command: np.ndarray | None = None   # ur_mock: the last good command before the fault
    force_bound: float | None = None         # glass_plant: largest good force; slosh_mpc: its limit, N
