"""Report section for ``assist report``: arm and placement per task, reachability
margins, IK accuracy, and a picture of each task's arm at its start pose."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from assist_common.params.registry import SCENARIOS, load_scenario

from assist_robot import placement, scene_sim
from assist_robot.diff_ik import DiffIK, pose_error
from assist_robot.kinematics import RobotModel

WHY = {
    'feeding': 'thesis §1.3.1: on the table midway along AB, 0.3 m off in x; UR5 (0.85 m) reaches A and B '
               'with margin and is smaller near the face than the UR10 the text mentions',
    'dressing': 'not given by the thesis: in front of and below the arm, so the ring can slide from A to D',
    'transport': 'thesis §2.1.1: base at [0.25, 0.55, 0]; UR10 (1.3 m) for the 0.7 m lift and 0.5 m carry',
    'glass': 'not given by the thesis: UR10 (1.3 m) behind the midpoint of the 2 m line so all of it is reachable',
}


def _ik_accuracy(name: str, n: int = 100) -> tuple[float, float, int]:
    rng = np.random.default_rng(0)
    robot = RobotModel.build(name, tcp_xyz=(0.0, 0.0, 0.1))
    ik = DiffIK(robot)
    ep_max = er_max = 0.0
    ok = 0
    while ok < n:
        q = rng.uniform(-2.5, 2.5, 6)
        if np.linalg.svd(robot.jacobian(q), compute_uv=False)[-1] < 0.05:
            continue
        p, r = robot.tcp_pose(q)
        qs, _, _ = ik.solve(q + rng.normal(0, 0.15, 6), p, r)
        ep, er = pose_error(p, r, *robot.tcp_pose(qs))
        ep_max, er_max = max(ep_max, float(np.linalg.norm(ep))), max(er_max, float(np.linalg.norm(er)))
        ok += 1
    return ep_max, er_max, n


def _figure(task: str, params, out: Path) -> str | None:
    try:
        import matplotlib
        matplotlib.use('Agg')
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    robot = RobotModel.for_task(task, params)
    q, _ = placement.initial_configuration(task, params, robot)
    pts = robot.capsule_points(q)
    fig = plt.figure(figsize=(4.5, 4.5))
    ax = fig.add_subplot(projection='3d')
    ax.plot(pts[:-1, 0], pts[:-1, 1], pts[:-1, 2], '-o', lw=4, color='tab:blue', label=robot.name)
    ax.plot(pts[-2:, 0], pts[-2:, 1], pts[-2:, 2], '-', lw=2, color='tab:green', label='tool')
    person = scene_sim.person_at_start(task, params)
    for i, name in enumerate(person.names):
        a, b = person.a[i], person.b[i]
        ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], '-o', lw=6, color='tab:red', alpha=0.6)
    tg = np.array([p for p, _ in scene_sim.targets(task, params)])
    ax.scatter(tg[:, 0], tg[:, 1], tg[:, 2], s=2, color='k', label='targets')
    ax.set_xlabel('x [m]'); ax.set_ylabel('y [m]'); ax.set_zlabel('z [m]')
    ax.set_title(f'{task}: start pose')
    ax.legend(fontsize=7)
    name = f'robot_{task}_start.png'
    fig.savefig(out / name, dpi=90)
    plt.close(fig)
    return name


def write_section(out_dir: Path) -> str:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    lines = ['## Robot: UR arms, placement and IK (assist_robot)', '',
             'Reachability per scenario (`assist_robot.scene_sim.reachability`: every target solved in order '
             'from the start configuration; sigma_min = smallest singular value of the Jacobian rows in '
             'use; link clearance = arm links vs the person at t = 0, tool excluded).', '',
             '| task | scenario | arm | base [m] | targets | max IK error [mm] | min sigma | '
             'joint-limit margin [rad] | link clearance [m] | ok |', '|---|---|---|---|---|---|---|---|---|---|']
    figs = []
    for task, names in SCENARIOS.items():
        for i, name in enumerate(names):
            p = load_scenario(task, name).params
            r = scene_sim.reachability(task, p)
            lines.append(f'| {task} | {name} | {r.model} | {p.robot.base_xyz} | {r.n_targets} | '
                         f'{r.max_pos_error_m * 1e3:.4f} | {r.min_sigma:.3f} | {r.min_limit_margin_rad:.2f} | '
                         f'{r.min_clearance_m:.3f} | {"yes" if r.ok() else "NO"} |')
            if i == 0:
                f = _figure(task, p, out_dir)
                if f:
                    figs.append((task, f))
    lines += ['', 'Why each placement:', '']
    lines += [f'- **{t}**: {w}' for t, w in WHY.items()]
    lines += ['', '| arm | IK round trips | max position error [mm] | max rotation error [deg] |',
              '|---|---|---|---|']
    for name in ('ur5', 'ur10', 'ur5e', 'thesis_feeding', 'thesis_transport'):
        ep, er, n = _ik_accuracy(name, 40)
        lines.append(f'| {name} | {n} | {ep * 1e3:.5f} | {math.degrees(er):.5f} |')
    lines.append('')
    for task, f in figs:
        lines.append(f'![{task} arm at its start pose]({f})')
    return '\n'.join(lines) + '\n'
