"""Latency study: the moving-obstacle scenarios planned on delayed measurements,
with and without prediction, in `assist sim` (``measurement.in_sim`` true).

For feeding ``moving_hand_f1..f4`` and dressing ``dynamic_*``, every combination of
measurement rate (:data:`RATES`, Hz), added latency (:data:`LATENCIES`, s: each sample is
seen this long after its stamp) and ``planner.predict_obstacles`` (off / on) is simulated
at a given Δt. A case gives success and the clearance the contract's collision is judged
on, in metres (negative = collision):

- feeding: ``min_clearance_hand_m``, the spoon point's distance from the hand surfaces;
- dressing: the ring's margin (ring − arm radius) − max ‖X − T‖ (30 mm − the largest
  distance of the ring centre from the true axis);

and the task time at which that clearance was smallest (``worst_t_s``).

The graph equivalent of one case is
``assist run TASK --scenario NAME --set <measurement>.latency_s=L --set <measurement>.rate_hz=R
[--set planner.predict_obstacles=false]``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from assist_common.params.dressing import THESIS_LOOP as DRESSING_THESIS_LOOP
from assist_common.params.registry import SCENARIOS, load_scenario

from . import dressing_sim, feeding_sim, vec3
from .arm_axis import ArmAxis

RATES = (30.0, 15.0, 10.0)
LATENCIES = (0.0, 0.02, 0.05)
FEEDING = tuple(f'moving_hand_f{i}' for i in range(1, 5))
DRESSING = tuple(n for n in SCENARIOS['dressing'] if n.startswith('dynamic_'))
MEASUREMENT = {'feeding': 'human.measurement', 'dressing': 'measurement'}


@dataclass(frozen=True)
class Case:
    task: str
    scenario: str
    rate_hz: float
    latency_s: float
    predict: bool

    def overrides(self, dt: float) -> dict:
        """Without prediction: the thesis's loop (dressing: every addition of ours off)."""
        m = MEASUREMENT[self.task]
        loop = {'planner.predict_obstacles': self.predict}
        if self.task == 'dressing' and not self.predict:
            loop = dict(DRESSING_THESIS_LOOP)
        return {'dt': dt, f'{m}.in_sim': True, f'{m}.rate_hz': self.rate_hz, f'{m}.latency_s': self.latency_s,
                **loop}


@dataclass(frozen=True)
class Outcome:
    success: bool
    collision: bool
    clearance_m: float          # see module doc
    completion_time_s: float | None
    worst_t_s: float            # task time of the smallest clearance [s]


def run(case: Case, dt: float) -> Outcome:
    p = load_scenario(case.task, case.scenario, case.overrides(dt)).params
    if case.task == 'feeding':
        r = feeding_sim.simulate(p)
        m, tr = r.metrics, r.trace
        clearance = m['min_clearance_hand_m']
        per_step = np.minimum(np.linalg.norm(tr['ee'] - tr['right_hand'], axis=1) - p.human.right_hand.radius,
                              np.linalg.norm(tr['ee'] - tr['left_hand'], axis=1) - p.human.left_hand.radius)
    else:
        r = dressing_sim.simulate(p)
        m, tr = r.metrics, r.trace
        clearance = m['allowed_axis_distance_m'] - m['max_axis_distance_m']
        per_step = -np.array([ArmAxis.from_points(a).closest(vec3.as_vec(x)).distance
                              for a, x in zip(tr['arm'], tr['ee'])])
    worst = float(tr['t'][int(np.argmin(per_step))])
    return Outcome(bool(m['success']), bool(m['collision']), float(clearance), m['completion_time_s'], worst)


def cases(tasks=('feeding', 'dressing')) -> list[Case]:
    names = {'feeding': FEEDING, 'dressing': DRESSING}
    return [Case(task, name, rate, lat, pred) for task in tasks for name in names[task]
            for rate in RATES for lat in LATENCIES for pred in (False, True)]


def sweep(dt: float, tasks=('feeding', 'dressing')) -> dict[Case, Outcome]:
    return {c: run(c, dt) for c in cases(tasks)}
