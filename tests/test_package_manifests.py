"""Floors and manifests: each package.xml declares exactly what its modules import,
and imports only point down (shared/reference/house.md).

Exec dependencies are the imports of a package's modules; test dependencies the
extra imports of its ``test/`` files. Python libraries are declared by their rosdep
keys (:data:`ROSDEP`).
"""
from __future__ import annotations

import ast
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / 'src'
PACKAGES = sorted(p.parent.name for p in SRC.glob('*/package.xml'))

#: import name -> rosdep key of the Python libraries the workspace uses.
ROSDEP = {
    'numpy': 'python3-numpy', 'numba': 'python3-numba', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
    'pydantic': 'python3-pydantic', 'annotated_types': 'python3-annotated-types',
    'matplotlib': 'python3-matplotlib', 'pytest': 'python3-pytest',
    'hypothesis': 'python3-hypothesis', 'pinocchio': 'pinocchio', 'coal': 'coal',
    'filterpy': 'python3-filterpy-pip', 'osqp': 'python3-osqp-pip', 'mcap': 'python3-mcap-pip',
    'mcap_ros2': 'python3-mcap-ros2-support-pip', 'rosbags': 'python3-rosbags-pip',
    'dask': 'python3-dask', 'distributed': 'python3-distributed', 'rich': 'python3-rich',
    'foxglove': 'python3-foxglove-sdk-pip', 'psutil': 'python3-psutil', 'websockets': 'python3-websockets',
}
#: ROS packages imported under their own names.
ROS = {'rclpy', 'std_msgs', 'geometry_msgs', 'sensor_msgs', 'nav_msgs', 'visualization_msgs',
       'diagnostic_msgs', 'std_srvs', 'builtin_interfaces', 'rcl_interfaces', 'rosgraph_msgs',
       'ament_index_python', 'launch', 'launch_ros', 'lifecycle_msgs'}
#: The floors; an import may only point to a lower floor (or the same package).
#: assist_estimator (what is known of the person: the person state, the hand tracker) sits below
#: the packages that act on it: the planners and ik_node share its person state.
FLOOR = {'assist_common': 1, 'human_sim': 2, 'assist_estimator': 2, 'assist_planner': 3,
         'assist_mpc': 3, 'assist_robot': 3, 'assist_bags': 3, 'assist_bringup': 4}
CONTROLLERS = ('assist_planner', 'assist_estimator', 'assist_mpc', 'assist_robot')


def _imports(path: Path) -> set[str]:
    out = set()
    for n in ast.walk(ast.parse(path.read_text())):
        if isinstance(n, ast.Import):
            out |= {a.name.split('.')[0] for a in n.names}
        elif isinstance(n, ast.ImportFrom) and n.module and n.level == 0:
            out.add(n.module.split('.')[0])
    return out


def _keys(mods: set[str], own: str) -> set[str]:
    keys = set()
    for m in mods:
        if m == own or m in sys.stdlib_module_names or m == '__future__':
            continue
        if m in PACKAGES or m in ROS:
            keys.add(m)
        elif m in ROSDEP:
            keys.add(ROSDEP[m])
        else:
            raise AssertionError(f'{own}: import {m!r} has no rosdep key in this test (add it to ROSDEP)')
    return keys


def _modules(pkg: str) -> list[Path]:
    return sorted((SRC / pkg / pkg).rglob('*.py'))


def _launch_files(pkg: str) -> list[Path]:
    return sorted((SRC / pkg).glob('launch/*.py'))


def declared(pkg: str) -> tuple[set[str], set[str]]:
    root = ET.parse(SRC / pkg / 'package.xml').getroot()
    run = {e.text.strip() for tag in ('depend', 'exec_depend') for e in root.iter(tag)}
    test = {e.text.strip() for e in root.iter('test_depend')}
    return run, test


def needed(pkg: str) -> tuple[set[str], set[str]]:
    run = set()
    for f in _modules(pkg) + _launch_files(pkg):
        run |= _keys(_imports(f), pkg)
    test = set()
    for f in sorted((SRC / pkg / 'test').glob('*.py')):
        test |= _keys(_imports(f), pkg)
    return run, test - run


@pytest.mark.parametrize('pkg', PACKAGES)
def test_package_xml_declares_exactly_what_the_code_imports(pkg):
    (run_d, test_d), (run_n, test_n) = declared(pkg), needed(pkg)
    assert run_d == run_n, (f'{pkg}/package.xml exec: missing {sorted(run_n - run_d)}, '
                            f'not imported {sorted(run_d - run_n)}')
    assert test_d == test_n, (f'{pkg}/package.xml test: missing {sorted(test_n - test_d)}, '
                              f'not imported {sorted(test_d - test_n)}')


@pytest.mark.parametrize('pkg', PACKAGES)
def test_imports_point_down_only(pkg):
    for f in _modules(pkg):
        for m in _imports(f) & set(PACKAGES) - {pkg}:
            assert FLOOR[m] < FLOOR[pkg] or (m == 'human_sim' and pkg in CONTROLLERS), \
                f'{f.relative_to(ROOT)} imports {m} (floor {FLOOR[m]}) from floor {FLOOR[pkg]}'


@pytest.mark.parametrize('pkg', CONTROLLERS)
def test_controllers_know_the_person_only_from_topics(pkg):
    """Only the no-ROS simulations and report parts may use the simulated person."""
    for f in _modules(pkg):
        if f.stem.endswith('_sim') or f.stem == 'report':
            continue
        assert 'human_sim' not in _imports(f), f'{f.relative_to(ROOT)} imports human_sim'


def test_every_package_has_a_floor():
    assert set(PACKAGES) == set(FLOOR)
