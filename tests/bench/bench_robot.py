"""One differential-IK step and one whole-arm clearance evaluation (issue 6 budget: 50 / 100 us)."""
import timeit

from assist_common.params.registry import load_scenario
from assist_robot import scene_sim, task_geometry
from assist_robot.diff_ik import DiffIK, IKSettings
from assist_robot.kinematics import RobotModel
from assist_robot.clearance import arm_clearance
from assist_robot.placement import initial_configuration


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
        out.append({'name': f'robot.ik_step[{task}/{p.robot.model}/{p.robot.ik_mode}]', 'value': t_ik * 1e6,
                    'unit': 'us', 'compared_with': 'issue 6 goal: < 50 us'})
        out.append({'name': f'robot.clearance[{task}/{len(person)} parts]', 'value': t_cl * 1e6,
                    'unit': 'us', 'compared_with': 'issue 6 goal: < 100 us (incl. FK of the chain)'})
    return out


if __name__ == '__main__':
    for row in run():
        print(row)
