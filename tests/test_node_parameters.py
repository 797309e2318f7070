"""A node-level parameter out of its range: every contract node refuses it before spinning —
exit code 2, exactly one line on stderr naming the key, no traceback (contract: exit 2 for
bad arguments, message on stderr; param_ranges.ParameterRefused through spin_node).

The processes start together (each exits on its own after reading its parameters), in one
ROS domain of the module's.
"""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from assist_bringup.testing import isolated_domain

EXIT_TIMEOUT_S = 120.0   # many interpreters importing at once on a loaded machine

#: id -> (package, executable, the refused parameter, its value as `-p k:=v` text, other params)
CASES = {
    'human_sim': ('human_sim', 'human_sim', 'truth_rate_hz', '0.0', {}),
    'feeding_planner': ('assist_planner', 'feeding_planner', 'max_step_s', '5.0', {}),
    'dressing_planner': ('assist_planner', 'dressing_planner', 'max_step_s', '5.0', {}),
    'hand_tracker': ('assist_estimator', 'hand_tracker', 'kf.r', '-1.0', {}),
    'imitation_controller': ('assist_estimator', 'imitation_controller', 'lookahead_s', '5.0', {}),
    'slosh_mpc': ('assist_mpc', 'slosh_mpc', 'state_timeout_s', '0.0', {}),
    'glass_plant': ('assist_mpc', 'glass_plant', 'rate_hz', '0.0', {}),
    'ik_node': ('assist_robot', 'ik_node', 'target_timeout_s', '0.0', {}),
    'ik_node-ssm': ('assist_robot', 'ik_node', 'robot.ssm.reaction_time_s', '0.0', {}),
    'ur_mock': ('assist_robot', 'ur_mock', 'rate_hz', '0.0', {}),
    'ur_mock-nan': ('assist_robot', 'ur_mock', 'rate_hz', '.nan', {}),
    'ur_mock-type': ('assist_robot', 'ur_mock', 'rate_hz', 'fast', {}),
    'ur_mock-speed_scaling': ('assist_robot', 'ur_mock', 'speed_scaling', '1.5', {}),
    'ur_mock-hand_guide': ('assist_robot', 'ur_mock', 'hand_guide_offset_rad', '[1.0,0.0,0.0,0.0,0.0,0.0]', {}),
    'ik_node-driver': ('assist_robot', 'ik_node', 'speed_scaling_timeout_s', '0.0', {}),
    'recorder': ('assist_bringup', 'recorder', 'chunk_size', '1', {'bag_dir': '{tmp}/bag'}),
    'player': ('assist_bringup', 'player', 'clock_rate_hz', '0.0', {'bag_path': '{bag}'}),
}


@pytest.fixture(scope='module')
def results(tmp_path_factory, player_bag):
    """Every case started at once; {id: (returncode, stdout, stderr)} filled in as they end."""
    procs = {}
    with isolated_domain() as did:
        env = {**os.environ, 'ROS_DOMAIN_ID': str(did), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
               'PYTHONUNBUFFERED': '1'}
        env.pop('ASSIST_NICE', None)
        for cid, (pkg, exe, key, value, other) in CASES.items():
            tmp = tmp_path_factory.mktemp(cid)
            args = [sys.executable, '-m', 'assist_bringup.cli', 'node', pkg, exe, '--ros-args',
                    '-p', f'{key}:={value}']
            for k, v in other.items():
                args += ['-p', f'{k}:={v.format(tmp=tmp, bag=player_bag)}']
            procs[cid] = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                          stdin=subprocess.DEVNULL, env=env, start_new_session=True)
    out = {}
    try:
        for cid, p in procs.items():
            try:
                so, se = p.communicate(timeout=EXIT_TIMEOUT_S)
                out[cid] = (p.returncode, so, se)
            except subprocess.TimeoutExpired:
                p.kill()
                so, se = p.communicate()
                out[cid] = (None, so, se)
        yield out
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()


@pytest.mark.parametrize('cid', list(CASES))
def test_out_of_range_parameter_exits_2_with_one_line(results, cid):
    pkg, exe, key, value, _ = CASES[cid]
    rc, out, err = results[cid]
    what = f'{pkg}/{exe} -p {key}:={value}'
    assert rc is not None, f'{what}: still running after {EXIT_TIMEOUT_S} s (not refused)\n{err[-3000:]}'
    assert 'Traceback' not in err, f'{what}: traceback on stderr\n{err[-3000:]}'
    assert rc == 2, f'{what}: exit code {rc}, expected 2\nstderr:\n{err[-3000:]}'
    lines = err.splitlines()
    assert len(lines) == 1, f'{what}: {len(lines)} lines on stderr, expected exactly one:\n{err[-3000:]}'
    assert key in lines[0], f'{what}: the line does not name {key!r}: {lines[0]!r}'
