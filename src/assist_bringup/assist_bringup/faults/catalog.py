"""The catalog: for every node, how it is run alone, every input it reads, and the cases.

A :class:`Session` is one node process started with fixed parameters (a node with an
option that changes its inputs, e.g. ``planner.use_tracker``, has a second session); its
:class:`Input` s are the streams the harness plays (topic, message shape, rate, QoS,
whether the node must hold without it, and which node parameter holds its timeout). A
:class:`Case` is one fault on one input (or a node-level fault: a parameter out of range
at start, SIGTERM at the end).

Sessions run with ``time_limit_s`` raised so that no node fails for lack of time while
faults are played, and with a hand path long enough that the box co-transport never
counts as placed; nothing else is changed from the scenario's defaults.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from assist_common import topics

from .kinds import APPLICABLE, KINDS

NODES = ('feeding_planner', 'dressing_planner', 'hand_tracker', 'imitation_controller', 'slosh_mpc',
         'glass_plant', 'ik_node', 'ur_mock', 'human_sim')
LONG_RUN_S = 3600.0


@dataclass(frozen=True)
class Input:
    """One stream the node reads. ``required``: the node must hold while it is stale;
    ``timeout_param``: the node parameter with the stream's timeout [s] (``timeout_s``
    when the node has none); ``kinds``: the faults played (default: all that apply)."""

    name: str
    topic: str
    shape: str
    rate_hz: float
    qos: str = 'stream'
    required: bool = True
    timeout_param: str | None = None
    timeout_s: float = 0.5
    kinds: tuple[str, ...] | None = None
    play: bool = True               # published as good data (False: only while faulted)

    def fault_kinds(self) -> tuple[str, ...]:
        k = APPLICABLE[self.shape]
        return k if self.kinds is None else tuple(x for x in k if x in self.kinds)


@dataclass(frozen=True)
class Session:
    """``judge``: which predicates read the outputs (see :mod:`.predicates`)."""

    label: str
    node: str
    package: str
    executable: str
    task: str
    scenario: str
    params: dict[str, Any]
    judge: str
    period_s: float
    inputs: tuple[Input, ...]
    world: str
    faulted: tuple[str, ...] | None = None    # inputs faults are played on (default: all)
    publishes_start: bool = True              # the harness starts the task (/assist/start)
    person_parts: tuple[str, ...] = ()        # parts the output must never approach

    def input(self, name: str) -> Input:
        return next(i for i in self.inputs if i.name == name)


@dataclass(frozen=True)
class Case:
    node: str
    session: str
    input: str            # '' for node-level faults
    kind: str
    param: tuple[str, Any] | None = None

    @property
    def klass(self) -> str:
        return KINDS[self.kind].klass

    @property
    def id(self) -> str:
        what = self.input or (f'{self.param[0]}={self.param[1]}' if self.param else 'node')
        return f'{self.session}:{what}:{self.kind}'


def _pose(name, part=None, **kw) -> Input:
    return Input(name, topics.measured(part or name), 'pose', 30.0, **kw)


def _twist(part, **kw) -> Input:
    return Input(f'{part}_twist', topics.measured(part, 'twist'), 'twist', 30.0, required=False, **kw)


#: Kinds played on an input read by the same code as another one fully covered (a second
#: hand, the torso beside the head): one value, one frame, one stale fault.
SAME_PATH = ('nan', 'frame', 'stale')
PERSON_TIMEOUT = 'person_timeout_s'
START = Input('start', topics.START, 'start', 0.0, qos='latched', required=False)
PLANNER_TIMEOUT = 'planner.input_timeout_s'

SESSIONS: tuple[Session, ...] = (
    Session('feeding_planner', 'feeding_planner', 'assist_planner', 'feeding_planner', 'feeding', 'no_obstacles',
            {'time_limit_s': LONG_RUN_S}, 'target', 0.01,
            (_pose('head', timeout_param=PLANNER_TIMEOUT), _pose('right_hand', timeout_param=PLANNER_TIMEOUT),
             _pose('left_hand', timeout_param=PLANNER_TIMEOUT), _twist('right_hand', timeout_param=PLANNER_TIMEOUT),
             _twist('left_hand', timeout_param=PLANNER_TIMEOUT), START),
            'feeding', person_parts=('head', 'right_hand', 'left_hand')),
    Session('feeding_planner/tracker', 'feeding_planner', 'assist_planner', 'feeding_planner', 'feeding',
            'no_obstacles', {'time_limit_s': LONG_RUN_S, 'planner.use_tracker': True}, 'target', 0.01,
            (_pose('head', timeout_param=PLANNER_TIMEOUT), _pose('left_hand', timeout_param=PLANNER_TIMEOUT),
             _twist('left_hand', timeout_param=PLANNER_TIMEOUT),
             Input('hand_estimate', topics.HAND_ESTIMATE, 'odom', 100.0, timeout_param=PLANNER_TIMEOUT), START),
            'feeding', faulted=('hand_estimate',), person_parts=('head', 'right_hand', 'left_hand')),
    Session('dressing_planner', 'dressing_planner', 'assist_planner', 'dressing_planner', 'dressing', 'static_0',
            {'time_limit_s': LONG_RUN_S}, 'target', 0.01,
            (Input('arm_axis', topics.measured('arm_axis', 'path'), 'path', 30.0, timeout_param=PLANNER_TIMEOUT),
             START),
            'dressing', person_parts=('arm_axis', 'shoulder')),
    Session('hand_tracker', 'hand_tracker', 'assist_estimator', 'hand_tracker', 'transport', 'tremor_q0.1_r10',
            {}, 'estimate', 0.01,
            (Input('right_hand', topics.measured('right_hand'), 'pose', 10.0, timeout_param='stale_after_s'),
             Input('right_hand_twist', topics.measured('right_hand', 'twist'), 'twist', 10.0,
                   timeout_param='stale_after_s')),
            'hand_circle', person_parts=('right_hand',)),
    Session('imitation_controller', 'imitation_controller', 'assist_estimator', 'imitation_controller', 'transport',
            'direct_ideal', {'time_limit_s': LONG_RUN_S, 'hand.speed': 0.001}, 'target', 0.01,
            (Input('right_hand', topics.measured('right_hand'), 'pose', 10.0,
                   timeout_param='imitation.input_timeout_s'),
             Input('right_hand_twist', topics.measured('right_hand', 'twist'), 'twist', 10.0, required=False,
                   timeout_param='imitation.input_timeout_s'), START),
            'hand_circle', person_parts=('right_hand',)),
    Session('imitation_controller/kalman', 'imitation_controller', 'assist_estimator', 'imitation_controller',
            'transport', 'tremor_q0.1_r10', {'time_limit_s': LONG_RUN_S, 'hand.speed': 0.001}, 'target', 0.01,
            (Input('hand_estimate', topics.HAND_ESTIMATE, 'odom', 100.0, timeout_param='imitation.input_timeout_s'),
             START),
            'hand_circle', faulted=('hand_estimate',), person_parts=('right_hand',)),
    Session('slosh_mpc', 'slosh_mpc', 'assist_mpc', 'slosh_mpc', 'glass', 'fast',
            {'time_limit_s': LONG_RUN_S}, 'glass', 0.01,
            (Input('reference', topics.measured('right_hand'), 'pose', 10.0, timeout_param='mpc.input_timeout_s'),
             Input('reference_twist', topics.measured('right_hand', 'twist'), 'twist', 10.0, required=False,
                   timeout_param='mpc.input_timeout_s'),
             Input('glass_state', topics.GLASS_JOINT_STATES, 'glass_joints', 200.0, timeout_param='state_timeout_s',
                   timeout_s=0.2),
             START),
            'glass_mpc'),
    Session('glass_plant', 'glass_plant', 'assist_mpc', 'glass_plant', 'glass', 'fast', {}, 'plant', 0.002,
            (Input('force', topics.GLASS_FORCE, 'wrench', 100.0, qos='setpoint', timeout_param='command_timeout_s',
                   timeout_s=0.05),),
            'glass_force', publishes_start=False),
    Session('ik_node', 'ik_node', 'assist_robot', 'ik_node', 'feeding', 'no_obstacles', {}, 'ik', 0.002,
            (Input('target', topics.EE_TARGET, 'pose', 100.0, qos='setpoint', timeout_param='target_timeout_s'),
             Input('target_twist', topics.EE_TWIST, 'twist', 100.0, qos='setpoint', required=False,
                   timeout_param='target_timeout_s'),
             Input('joint_states', topics.JOINT_STATES, 'ur_joints', 250.0, qos='joint_states',
                   timeout_param='joint_states_timeout_s', timeout_s=0.2),
             _pose('head', timeout_param=PERSON_TIMEOUT, timeout_s=0.4),
             _pose('right_hand', timeout_param=PERSON_TIMEOUT, timeout_s=0.4),
             _pose('torso', timeout_param=PERSON_TIMEOUT, timeout_s=0.4, kinds=SAME_PATH),
             _pose('left_hand', timeout_param=PERSON_TIMEOUT, timeout_s=0.4, kinds=SAME_PATH),
             _twist('right_hand', timeout_param=PERSON_TIMEOUT, kinds=SAME_PATH),
             _twist('left_hand', timeout_param=PERSON_TIMEOUT, kinds=SAME_PATH),
             Input('speed_scaling', topics.SPEED_SCALING, 'scaling', 100.0, qos='speed_scaling',
                   timeout_param='speed_scaling_timeout_s', timeout_s=0.5),
             Input('program_running', topics.PROGRAM_RUNNING, 'program', 0.0, qos='latched', required=False)),
            'arm', publishes_start=False, person_parts=('head', 'right_hand', 'left_hand', 'torso')),
    Session('ur_mock', 'ur_mock', 'assist_robot', 'ur_mock', 'feeding', 'no_obstacles', {}, 'mock', 0.002,
            (Input('command', topics.JOINT_COMMANDS, 'ur_command', 200.0, qos='command', required=False),),
            'mock_command', publishes_start=False),
    Session('human_sim', 'human_sim', 'human_sim', 'human_sim', 'feeding', 'moving_hand_f2',
            {'start_delay_s': 0.5}, 'person', 0.01,
            (Input('start', topics.START, 'start', 0.0, qos='latched', required=False, play=False),
             Input('foreign_pose', topics.measured('right_hand'), 'pose', 30.0, required=False, kinds=('storm',),
                   play=False)),
            'person_source', publishes_start=False),
)

#: Node parameters out of their range (or inconsistent) at start: exit 2, one line naming the key.
BAD_PARAMETERS: dict[str, tuple[tuple[str, Any], ...]] = {
    'feeding_planner': (('max_step_s', 5.0), ('planner.rate_hz', 0.0)),
    'dressing_planner': (('max_step_s', 5.0), ('planner.input_timeout_s', -1.0)),
    'hand_tracker': (('kf.r', -1.0), ('rate_hz', 0.0)),
    'imitation_controller': (('lookahead_s', 5.0), ('imitation.rate_hz', 0.0)),
    'slosh_mpc': (('state_timeout_s', 0.0), ('mpc.horizon', 0)),
    'glass_plant': (('rate_hz', 0.0), ('max_step_s', 1.0)),
    'ik_node': (('target_timeout_s', 0.0), ('gain', -1.0), ('speed_scaling_timeout_s', 0.0)),
    'ur_mock': (('rate_hz', 0.0), ('robot.control_rate_hz', -5.0), ('speed_scaling', 1.5),
                ('hand_guide_offset_rad', [1.0, 0.0, 0.0, 0.0, 0.0, 0.0])),
    'human_sim': (('truth_rate_hz', 0.0), ('start_delay_s', -1.0), ('human.measurement.rate_hz', 0.0),
                  ('scenario', 'no_such_scenario')),
}


def session(label: str) -> Session:
    return next(s for s in SESSIONS if s.label == label)


def sessions_of(node: str) -> tuple[Session, ...]:
    return tuple(s for s in SESSIONS if s.node == node)


def stream_cases(s: Session) -> list[Case]:
    out = []
    for inp in s.inputs:
        if s.faulted is not None and inp.name not in s.faulted:
            continue
        out += [Case(s.node, s.label, inp.name, k) for k in inp.fault_kinds()]
    return out


def parameter_cases(node: str) -> list[Case]:
    first = sessions_of(node)[0]
    return [Case(node, first.label, '', 'parameter', p) for p in BAD_PARAMETERS.get(node, ())]


def cases(nodes=NODES) -> list[Case]:
    """Every case of the given nodes, in run order (per session: streams, then SIGTERM;
    then the node's parameter cases)."""
    out: list[Case] = []
    for n in nodes:
        for s in sessions_of(n):
            out += stream_cases(s) + [Case(n, s.label, '', 'sigterm')]
        out += parameter_cases(n)
    return out


def check_nodes(names) -> tuple[str, ...]:
    unknown = [n for n in names if n not in NODES]
    if unknown:
        raise ValueError(f'unknown node(s) {", ".join(unknown)}; known: {", ".join(NODES)}')
    return tuple(names) or NODES
