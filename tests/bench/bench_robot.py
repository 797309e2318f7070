"""One differential-IK step and one whole-arm clearance evaluation (budget: 50 / 100 us),
and one whole IKTracker tick (inputs, guard, IK step, limits, clearance) run back to back
against the same tick paced as the 500 Hz loop paces it (a 2 ms sleep before each): the CPU a
tick costs in a node is the paced figure, since a thread that wakes from a sleep starts with
cold caches (on this machine the paced tick costs about twice the hot one).
"""
import threading
import time
import timeit

import numpy as np

from assist_common.params.registry import load_scenario
from assist_robot import scene_sim, task_geometry
from assist_robot.diff_ik import DiffIK, IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.clearance import arm_clearance, segment_closest_reference
from assist_robot.placement import initial_configuration
from assist_robot.segment_kernel import segment_closest
from assist_robot.separation import SSMParams
from assist_robot.task_geometry import PersonPart
from assist_robot.tracking import IKTracker, TrackerConfig

PACED_TICKS = 1500


def _tracker_ticks(n: int, pause_s: float, ssm: SSMParams | None = SSMParams()) -> float:
    """Thread CPU [s] per IKTracker tick of the feeding graph (its four person parts,
    predicted, speed and separation monitoring on unless ``ssm`` is None), each with a
    fresh joint state, a 100 Hz target and twist and 30 Hz parts; ``pause_s`` of sleep
    before each tick."""
    p = load_scenario('feeding', 'two_hands').params
    robot = RobotModel.for_task('feeding', p)
    parts = task_geometry.person_parts('feeding', p)
    tr = IKTracker(robot, IKSettings(position_only=p.robot.ik_mode == 'position'),
                   TrackerConfig(predict_person=True, ssm=ssm), parts)
    q, _ = initial_configuration('feeding', p, robot)
    tp, rot = task_geometry.start_pose('feeding', p)
    person = scene_sim.person_at_start('feeding', p)
    centre = {n_: (person.a[i] + person.b[i]) / 2 for i, n_ in enumerate(person.names)}
    dt = 0.002
    for k in range(3):
        tr.set_joints(q, -0.004 + k * dt, -0.004 + k * dt)
    cpu = [0.0]

    def body():
        nonlocal q
        for k in range(n):
            if pause_s:
                time.sleep(pause_s)
            t = k * dt
            c = time.thread_time()
            tr.set_joints(q, t, t)
            if k % 5 == 0:
                tr.set_target(tp + [0.02 * np.sin(t), 0.0, 0.0], rot, t, t)
                tr.set_twist([0.02 * np.cos(t), 0.0, 0.0], [0.0, 0.0, 0.0], t, t)
            if k % 15 == 0:
                for part in parts:
                    tr.set_person(part.name, centre.get(part.name, tp + 0.4), t, t)
                    if part.kind == 'pose':
                        tr.set_person_twist(part.name, [0.0, 0.01, 0.0], t, t)
            res = tr.tick(t, dt)
            cpu[0] += time.thread_time() - c
            if res.q_cmd is not None:
                q = res.q_cmd
    th = threading.Thread(target=body)
    th.start()
    th.join()
    return cpu[0] / n


def _backing_away_ticks(n: int) -> float:
    """Thread CPU [s] per IKTracker tick that backs away: a hand 1 cm off the forearm of a
    resting UR5, coming at 0.3 m/s (every tick starts again from the same command)."""
    robot = RobotModel.build('ur5', tcp_xyz=(0.0, 0.0, 0.1))
    hand_part = PersonPart('right_hand', 'pose', 0.075)
    tr = IKTracker(robot, IKSettings(position_only=True), TrackerConfig(predict_person=True), (hand_part,))
    q0 = np.array([0.0, -1.2, 1.4, -1.0, -1.5, 0.0])
    pts = robot.capsule_points(q0)
    hand = 0.5 * (pts[3] + pts[4]) + [0.0, 0.0, robot.link_radius + hand_part.radius + 0.01]
    for k in range(3):
        tr.set_joints(q0, (k - 2) * 0.002, (k - 2) * 0.002)
    cpu = 0.0
    for k in range(n):
        t = k * 0.002
        tr.set_joints(q0, t, t)
        tr.set_target(robot.tcp_position(q0), None, t, t)
        tr.set_person('right_hand', hand, t, t)
        tr.set_person_twist('right_hand', [0.0, 0.0, -0.3], t, t)
        tr.q_cmd, tr._pts_cmd, tr._c_cmd = q0.copy(), None, None
        c = time.thread_time()
        res = tr.tick(t, 0.002)
        cpu += time.thread_time() - c
        assert res.reason == 'backing away from right_hand', res.reason
    return cpu / n


def run():
    out = []
    for task, name in (('feeding', 'two_hands'), ('dressing', 'static_45'), ('transport', 'direct_ideal'),
                       ('glass', 'fast')):
        p = load_scenario(task, name).params
        robot = RobotModel.for_task(task, p)
        ik = DiffIK(robot, IKSettings(position_only=p.robot.ik_mode == 'position'))
        q, _ = initial_configuration(task, p, robot)
        tp, tr = task_geometry.start_pose(task, p)
        tp = tp + 0.01
        person = scene_sim.person_at_start(task, p)
        n = 2000
        t_ik = min(timeit.repeat(lambda: ik.step(q, tp, tr, 0.002), number=n, repeat=3)) / n
        t_cl = min(timeit.repeat(lambda: arm_clearance(robot.capsule_points(q), robot.link_radius,
                                                       p.robot.tool_radius_m, person),
                                 number=n, repeat=3)) / n
        t_ref = min(timeit.repeat(lambda: ik.step_reference(q, tp, tr, 0.002), number=n, repeat=3)) / n
        pts = robot.capsule_points(q)
        t_seg = min(timeit.repeat(lambda: segment_closest(pts[:-1], pts[1:], person.a, person.b),
                                  number=n, repeat=3)) / n
        t_seg_ref = min(timeit.repeat(lambda: segment_closest_reference(pts[:-1], pts[1:], person.a, person.b),
                                      number=n, repeat=3)) / n
        out.append({'name': f'robot.ik_step[{task}/{p.robot.model}/{p.robot.ik_mode}]', 'value': t_ik * 1e6,
                    'unit': 'us', 'compared_with': f'goal: < 50 us; the compiled step (dls_kernel) against '
                                                   f'its numpy reference: {t_ik / t_ref:.2f}'})
        out.append({'name': f'robot.ik_step_reference[{task}/{p.robot.model}/{p.robot.ik_mode}]',
                    'value': t_ref * 1e6, 'unit': 'us', 'compared_with': 'DiffIK.step_reference (numpy, LAPACK)'})
        if len(person):
            out.append({'name': f'robot.segment_closest[{task}/{len(person)} parts]', 'value': t_seg * 1e6,
                        'unit': 'us', 'compared_with': f'8 arm segments x the parts, compiled (segment_kernel); '
                                                       f'against the numpy reference: {t_seg / t_seg_ref:.3f}'})
            out.append({'name': f'robot.segment_closest_reference[{task}/{len(person)} parts]',
                        'value': t_seg_ref * 1e6, 'unit': 'us', 'compared_with': 'clearance.segment_closest_reference'})
        out.append({'name': f'robot.clearance[{task}/{len(person)} parts]', 'value': t_cl * 1e6,
                    'unit': 'us', 'compared_with': 'goal: < 100 us (incl. FK of the chain)'})
    hot = _tracker_ticks(PACED_TICKS, 0.0)
    paced = _tracker_ticks(PACED_TICKS, 0.002)
    no_ssm = _tracker_ticks(PACED_TICKS, 0.0, ssm=None)
    backing = _backing_away_ticks(PACED_TICKS)
    out.append({'name': 'robot.tracker_tick[hot, no SSM]', 'value': no_ssm * 1e6, 'unit': 'us',
                'compared_with': 'the tick below without speed and separation monitoring'})
    out.append({'name': 'robot.tracker_tick[backing away]', 'value': backing * 1e6, 'unit': 'us',
                'compared_with': 'a tick that backs away (SSM pairs, Jacobians, the retreat QP), back to back'})
    out.append({'name': 'robot.tracker_tick[hot]', 'value': hot * 1e6, 'unit': 'us',
                'compared_with': 'IKTracker tick of the feeding graph with its inputs, back to back (CPU)'})
    out.append({'name': 'robot.tracker_tick[paced 2 ms]', 'value': paced * 1e6, 'unit': 'us',
                'compared_with': f'the same with a 2 ms sleep before each tick, as in ik_node; '
                                 f'paced/hot = {paced / hot:.2f}'})
    return out


if __name__ == '__main__':
    for row in run():
        print(row)
