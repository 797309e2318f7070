"""Report section: the graph runs (``bags/*/metrics.json`` written by ``assist run --bag``)
beside ``assist sim`` on the same scenario."""
from __future__ import annotations

import importlib
import json
from pathlib import Path

from assist_common.params.registry import load_scenario
from assist_common.results import finalize

KEYS = ('success', 'completion_time_s', 'collision', 'spilled', 'final_distance_m',
        'final_distance_DT_m', 'rms_error_m', 'ei_max_m', 'min_arm_clearance_m')


def _fmt(v):
    if isinstance(v, float):
        return f'{v:.4g}'
    return '–' if v is None else str(v)


def write_section(out_dir: Path, bags_dir: Path = Path('bags')) -> str:
    from ..cli import SIMULATORS
    runs = sorted(bags_dir.glob('*/metrics.json')) if bags_dir.is_dir() else []
    lines = ['\n## The node graphs (`assist run`) beside `assist sim`\n']
    if not runs:
        return '\n'.join(lines + ['_No graph runs found under `bags/` (run `make demo`)._\n'])
    lines += ['Each row is one `assist run` (every node its own process over Fast DDS, metrics from the '
              'graph\'s own topics: end-effector by forward kinematics of `/joint_states`) and, below it, '
              '`assist sim` of the same scenario (algorithms alone, thesis Δt).\n',
              '| run | ' + ' | '.join(KEYS) + ' | bag |', '|---|' + '---|' * (len(KEYS) + 1)]
    for path in runs:
        m = json.loads(path.read_text())
        scen = load_scenario(m['task'], m['scenario'])
        sim = importlib.import_module(SIMULATORS[m['task']]).simulate(scen.params)
        s = finalize(m['task'], m['scenario'], scen.params.dt, sim.metrics)
        bag = path.parent.name
        lines.append(f"| {m['task']}/{m['scenario']} run | " + ' | '.join(_fmt(m.get(k)) for k in KEYS)
                     + f' | `bags/{bag}` |')
        lines.append(f"| {m['task']}/{m['scenario']} sim | " + ' | '.join(_fmt(s.get(k)) for k in KEYS) + ' | |')
    return '\n'.join(lines) + '\n'
