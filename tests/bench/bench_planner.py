"""Cost of one planner step (feeding with two hands; dressing static and moving) and of
whole `assist sim` scenarios. Measures only; never asserts."""
import time
import timeit

from assist_common.params.registry import SCENARIOS, load_scenario
from assist_planner import detour, dressing_sim, feeding_sim
from assist_planner.arm_axis import ArmAxis
from assist_planner.dressing_controller import DressingConfig, DressingController
from assist_planner.feeding_controller import FeedingConfig, FeedingController, Obstacle
from assist_planner.ring_orientation import ring_rotation
from human_sim.scene import HumanSim


def _best(fn, n=5000):
    return min(timeit.repeat(fn, number=n, repeat=5)) / n * 1e6


def run():
    out = []
    p = load_scenario('feeding', 'two_hands').params
    ctrl = FeedingController(FeedingConfig.from_params(p))
    hands = [Obstacle((0.05, 0.5, 0.34), 0.075, (0.0, 0.0, 0.0)),
             Obstacle((-0.05, 0.35, 0.55), 0.075, (0.0, 0.0, 0.0))]
    head = Obstacle((0.0, 0.0, 0.6), 0.1)
    x = (0.01, 0.55, 0.35)
    us = _best(lambda: ctrl.step(x, hands, head, 0.01))
    out.append({'name': 'planner.feeding_step[two hands]', 'value': us, 'unit': 'us',
                'compared_with': f'goal 20 us; ratio {us / 20:.2f}'})
    a, b = tuple(p.path.start), tuple(p.path.goal)
    for body in (False, True):
        c = FeedingController(FeedingConfig.from_params(load_scenario('feeding', 'two_hands', {
            'planner.detour': True, 'planner.tool_body': body}).params))
        keep = c.keep_outs(hands, head)
        us = _best(lambda: detour.plan(a, b, keep), 50)
        label = 'tool body: 6-7 spheres per hand' if body else 'spoon point: one sphere per hand'
        out.append({'name': f'planner.detour_plan[two hands, {label}]', 'value': us, 'unit': 'us',
                    'compared_with': f'{len(keep)} keep-outs; at most one plan per detour_replan_s (0.1 s)'})
    dp = load_scenario('dressing', 'static_45').params
    dc = DressingController(DressingConfig.from_params(dp))
    pts = HumanSim.for_task('dressing', dp).truth(0).paths['arm_axis']
    axis = ArmAxis.from_points(pts)
    xd = (0.31, 0.01, 0.03)
    us = _best(lambda: dc.step(xd, axis, 0.01))
    out.append({'name': 'planner.dressing_step[static axis]', 'value': us, 'unit': 'us',
                'compared_with': f'goal 20 us; ratio {us / 20:.2f}'})
    us = _best(lambda: dc.step(xd, ArmAxis.from_points(pts), 0.01))
    out.append({'name': 'planner.dressing_step[axis rebuilt from A,B,C,D each step]', 'value': us, 'unit': 'us',
                'compared_with': f'goal 20 us; ratio {us / 20:.2f}'})
    us = _best(lambda: ring_rotation((0.7, 0.0, 0.7)).as_quat(), 2000)
    out.append({'name': 'planner.ring_orientation[scipy Rotation]', 'value': us, 'unit': 'us',
                'compared_with': 'published once per tick in the node, not in the sim hot loop'})
    for task, mod in (('feeding', feeding_sim), ('dressing', dressing_sim)):
        t0 = time.perf_counter()
        for name in SCENARIOS[task]:
            mod.simulate(load_scenario(task, name).params)
        s = time.perf_counter() - t0
        out.append({'name': f'planner.sim_all_{task}[dt=0.1]', 'value': s, 'unit': 's',
                    'compared_with': f'goal: both tasks under 1 s total ({len(SCENARIOS[task])} scenarios)'})
    t0 = time.perf_counter()
    feeding_sim.simulate(load_scenario('feeding', 'no_obstacles', {'dt': 0.002}).params)
    out.append({'name': 'planner.sim_feeding_no_obstacles[dt=0.002]', 'value': time.perf_counter() - t0,
                'unit': 's', 'compared_with': '5000 steps incl. human_sim truth per step'})
    return out


if __name__ == '__main__':
    for r in run():
        print(f"{r['name']:<60} {r['value']:10.3f} {r['unit']}  ({r['compared_with']})")
