"""The ROS packaging is real: colcon builds the workspace into the layout `ros2 run` uses."""
import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest
from geometry_msgs.msg import PoseStamped

from assist_bringup.testing import Listener, isolated_domain, ros_env

ROOT = Path(__file__).resolve().parents[1]
CONTRACT = {
    'human_sim': ['human_sim'],
    'assist_planner': ['feeding_planner', 'dressing_planner'],
    'assist_estimator': ['hand_tracker', 'imitation_controller'],
    'assist_mpc': ['slosh_mpc', 'glass_plant'],
    'assist_robot': ['ik_node', 'ur_mock'],
    'assist_bringup': ['recorder', 'player'],
}
#: Packages beside the contract's: the bottom floor, and the bags floor (whose recorder and
#: player are also installed under assist_bringup, as the contract has them).
EXTRA = {'assist_common': [], 'assist_bags': ['recorder', 'player']}


def _entry_points(pkg):
    tree = ast.parse((ROOT / 'src' / pkg / 'setup.py').read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Dict):
            for k, v in zip(node.keys, node.values):
                if isinstance(k, ast.Constant) and k.value == 'console_scripts':
                    return dict(i.replace(' ', '').split('=') for i in ast.literal_eval(v))
    return {}


def test_every_executable_names_a_module_that_exists():
    """Strict: no contract executable may point at a module that is not in the sources."""
    for pkg, exes in {**CONTRACT, **EXTRA}.items():
        eps = _entry_points(pkg)
        assert sorted(eps) == sorted(exes + (['assist'] if pkg == 'assist_bringup' else [])), pkg
        for exe, target in eps.items():
            module = target.split(':')[0]
            owner = module.split('.')[0]
            assert (ROOT / 'src' / owner / (module.replace('.', '/') + '.py')).is_file(), f'{pkg}/{exe}: {target}'


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    base = tmp_path_factory.mktemp('colcon')
    colcon = Path(sys.executable).parent / 'colcon'
    cmd = [str(colcon), 'build', '--base-paths', str(ROOT / 'ros2_ws' / 'src'),
           '--build-base', str(base / 'build'), '--install-base', str(base / 'install')]
    out = subprocess.run(cmd, cwd=base, capture_output=True, text=True, timeout=600,
                         env={**os.environ, 'COLCON_LOG_PATH': str(base / 'log')})
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return base / 'install'


def test_workspace_holds_exactly_the_eight_packages(install):
    pkgs = sorted(p.name for p in install.iterdir() if p.is_dir())
    assert pkgs == sorted({**CONTRACT, **EXTRA})


def test_executables_and_resource_index(install):
    for pkg, exe in [(p, e) for p, exes in {**CONTRACT, **EXTRA}.items() for e in exes]:
        path = install / pkg / 'lib' / pkg / exe
        assert path.is_file() and os.access(path, os.X_OK), f'{pkg}/{exe} missing at {path}'
    for pkg in {**CONTRACT, **EXTRA}:
        assert (install / pkg / 'share' / 'ament_index' / 'resource_index' / 'packages' / pkg).is_file()
        assert (install / pkg / 'share' / pkg / 'package.xml').is_file()


def test_installed_human_sim_publishes(install):
    site = [str(p) for p in install.glob('*/lib/python3*/site-packages')]
    with isolated_domain() as did:
        env = ros_env(did)
        env['PYTHONPATH'] = os.pathsep.join(site)
        exe = install / 'human_sim' / 'lib' / 'human_sim' / 'human_sim'
        with Listener({'/human/truth/head/pose': PoseStamped}) as lis:
            proc = subprocess.Popen([str(exe), '--ros-args', '-p', 'scenario:=no_obstacles'], env=env,
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
            try:
                ok = lis.wait_for('/human/truth/head/pose', 5, 30)
            finally:
                proc.terminate()
                out = proc.communicate(timeout=10)[0]
        assert ok, out
        # it ran the installed copy, not the source tree
        assert 'install' in subprocess.run([sys.executable, '-c', 'import human_sim; print(human_sim.__file__)'],
                                           env=env, capture_output=True, text=True).stdout
