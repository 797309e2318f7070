"""URDF of a task's arm for ``/robot_description`` (and for the Pinocchio model).

Tree: ``world`` --(fixed: robot.base_xyz, base_rpy)--> ``base_link`` -> the six UR
joints (``shoulder_pan_joint`` ... ``wrist_3_joint``) -> ``tool0`` (flange)
--(fixed: robot.tcp_xyz, tcp_rpy)--> ``tcp``.

- ``ur3``, ``ur5``, ``ur10``: example-robot-data's ``ur_description`` URDFs, with
  the visual/collision meshes, Gazebo and transmission tags removed (their
  ``package://`` paths do not resolve outside that package; ``/robot/markers``
  draws the arm instead) and the ``world_joint`` set to the placement.
- ``ur5e`` and the thesis arms: generated from the DH rows of :mod:`.dh`; joint i
  turns about z_{i-1} and the fixed part Tz(d) Tx(a) Rx(alpha) of row i is the
  origin of joint i+1 (of ``tool0`` for row 6), so ``base`` is the DH base
  frame and ``tool0`` the DH flange frame. As in UR's descriptions, ``base`` is
  ``base_link`` turned by pi about z for the UR arms (identity for the thesis arms).

Controller generation (:mod:`assist_common.ur_models`): ur3, ur5, ur10 and the thesis arms
are CB3 (their driver runs at 125 Hz), ur5e is e-Series (500 Hz).

Joint limits: UR's published ones, +-2 pi rad (elbow +-pi, as in UR's e-series
description), speeds in rad/s (CB3/e-series data sheets). The thesis does not
give limits for its arms: UR5's are used.
"""
from __future__ import annotations

import math
import site
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from assist_common.ur_joints import JOINT_NAMES  # noqa: F401  (re-exported: the one definition)

from .dh import DH_TABLES

MODELS: tuple[str, ...] = ('ur3', 'ur5', 'ur10', 'ur5e', 'thesis_feeding', 'thesis_transport')
_ERD_FILES = {'ur3': 'ur3_robot.urdf', 'ur5': 'ur5_robot.urdf', 'ur10': 'ur10_robot.urdf'}

TWO_PI = 2.0 * math.pi
_PI = math.pi


@dataclass(frozen=True)
class JointLimits:
    lower: tuple[float, ...]       # rad
    upper: tuple[float, ...]       # rad
    velocity: tuple[float, ...]    # rad/s
    acceleration: tuple[float, ...]  # rad/s^2 (our choice, see docs/assist_robot.md)


def _limits(vel: tuple[float, ...], acc: float = 15.0) -> JointLimits:
    return JointLimits((-TWO_PI, -TWO_PI, -_PI, -TWO_PI, -TWO_PI, -TWO_PI),
                       (TWO_PI, TWO_PI, _PI, TWO_PI, TWO_PI, TWO_PI), vel, (acc,) * 6)


_V180, _V120, _V360 = math.radians(180), math.radians(120), math.radians(360)
LIMITS: dict[str, JointLimits] = {
    'ur3': _limits((_V180, _V180, _V180, _V360, _V360, _V360)),
    'ur5': _limits((_V180,) * 6),
    'ur10': _limits((_V120, _V120, _V180, _V180, _V180, _V180)),
    'ur5e': _limits((_V180,) * 6),
    'thesis_feeding': _limits((_V180,) * 6),
    'thesis_transport': _limits((_V180,) * 6),
}

#: Capsule radius of the links for the whole-arm clearance, m (UR data-sheet link
#: diameters, rounded up; the thesis arms are given the UR5's).
LINK_RADIUS: dict[str, float] = {'ur3': 0.045, 'ur5': 0.06, 'ur10': 0.075, 'ur5e': 0.06,
                                 'thesis_feeding': 0.05, 'thesis_transport': 0.06}


def erd_urdf_dir() -> Path:
    """example-robot-data's ``ur_description/urdf`` folder in this Python environment."""
    roots = [sysconfig.get_paths()['purelib'], *site.getsitepackages()]
    for root in roots:
        d = Path(root) / 'cmeel.prefix/share/example-robot-data/robots/ur_description/urdf'
        if d.is_dir():
            return d
    raise FileNotFoundError('example-robot-data (ur_description URDFs) is not installed')


def _fmt(v) -> str:
    return ' '.join(f'{float(x):.10g}' for x in v)


def _origin(parent: ET.Element, xyz, rpy) -> None:
    ET.SubElement(parent, 'origin', xyz=_fmt(xyz), rpy=_fmt(rpy))


def _joint(root, name, kind, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> ET.Element:
    j = ET.SubElement(root, 'joint', name=name, type=kind)
    ET.SubElement(j, 'parent', link=parent)
    ET.SubElement(j, 'child', link=child)
    _origin(j, xyz, rpy)
    return j


def _link(root, name, mass: float = 0.0) -> None:
    link = ET.SubElement(root, 'link', name=name)
    if mass > 0:   # Pinocchio wants inertias on moving bodies only for dynamics; keep a small one
        inertial = ET.SubElement(link, 'inertial')
        ET.SubElement(inertial, 'mass', value=f'{mass:g}')
        _origin(inertial, (0, 0, 0), (0, 0, 0))
        ET.SubElement(inertial, 'inertia', ixx='0.01', ixy='0', ixz='0', iyy='0.01', iyz='0', izz='0.01')


def _dh_robot(model: str) -> ET.Element:
    table, lim = DH_TABLES[model], LIMITS[model]
    root = ET.Element('robot', name=model)
    _link(root, 'world')
    _link(root, 'base_link')
    _joint(root, 'world_joint', 'fixed', 'world', 'base_link')
    # As in UR's own description: the DH base frame `base` is base_link turned by pi
    # about z (REP-103 base_link faces the cable side). The thesis arms have no such turn.
    _link(root, 'base')
    _joint(root, 'base_link-base_fixed_joint', 'fixed', 'base_link', 'base',
           rpy=(0.0, 0.0, math.pi if model.startswith('ur') else 0.0))
    links = ('shoulder_link', 'upper_arm_link', 'forearm_link', 'wrist_1_link', 'wrist_2_link',
             'wrist_3_link')
    parent, xyz, rpy = 'base', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    for i, (name, row) in enumerate(zip(JOINT_NAMES, table)):
        _link(root, links[i], 1.0)
        j = _joint(root, name, 'revolute', parent, links[i], xyz, rpy)
        ET.SubElement(j, 'axis', xyz='0 0 1')
        ET.SubElement(j, 'limit', lower=f'{lim.lower[i]:.10g}', upper=f'{lim.upper[i]:.10g}',
                      velocity=f'{lim.velocity[i]:.10g}', effort='150')
        if row.offset:
            raise NotImplementedError('DH offsets are not used by any arm here')
        # Fixed part of this row: Tz(d) Tx(a) Rx(alpha) = translation (a, 0, d), roll alpha.
        parent, xyz, rpy = links[i], (row.a, 0.0, row.d), (row.alpha, 0.0, 0.0)
    _link(root, 'tool0')
    _joint(root, 'wrist_3_link-tool0_fixed_joint', 'fixed', parent, 'tool0', xyz, rpy)
    return root


def _erd_robot(model: str) -> ET.Element:
    root = ET.parse(erd_urdf_dir() / _ERD_FILES[model]).getroot()
    lim = LIMITS[model]
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ('visual', 'collision', 'gazebo', 'transmission'):
                parent.remove(child)
    for j in root.findall('joint'):
        if j.get('name') in JOINT_NAMES:
            i = JOINT_NAMES.index(j.get('name'))
            el = j.find('limit')
            el.set('lower', f'{lim.lower[i]:.10g}')
            el.set('upper', f'{lim.upper[i]:.10g}')
            el.set('velocity', f'{lim.velocity[i]:.10g}')
    root.set('name', model)
    return root


@lru_cache(maxsize=64)
def robot_urdf(model: str, base_xyz: tuple[float, ...] = (0.0, 0.0, 0.0),
               base_rpy: tuple[float, ...] = (0.0, 0.0, 0.0),
               tcp_xyz: tuple[float, ...] = (0.0, 0.0, 0.0),
               tcp_rpy: tuple[float, ...] = (0.0, 0.0, 0.0)) -> str:
    """The URDF text of ``model`` placed at (base_xyz [m], base_rpy [rad]) in
    ``world`` with a ``tcp`` frame at (tcp_xyz, tcp_rpy) in ``tool0``."""
    if model not in MODELS:
        raise ValueError(f'unknown robot model {model!r}; valid: {", ".join(MODELS)}')
    root = _erd_robot(model) if model in _ERD_FILES else _dh_robot(model)
    wj = [j for j in root.findall('joint') if j.get('name') == 'world_joint']
    if len(wj) != 1 or wj[0].find('parent').get('link') != 'world':
        raise RuntimeError(f'{model}: URDF has no world_joint from world')
    for o in wj[0].findall('origin'):
        wj[0].remove(o)
    _origin(wj[0], base_xyz, base_rpy)
    _link(root, 'tcp')
    _joint(root, 'tool0-tcp_fixed_joint', 'fixed', 'tool0', 'tcp', tcp_xyz, tcp_rpy)
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding='unicode') + '\n'


def rpy_matrix(rpy) -> np.ndarray:
    """URDF rpy (fixed-axis X then Y then Z) -> rotation matrix: Rz(y) Ry(p) Rx(r)."""
    return Rotation.from_euler('xyz', rpy).as_matrix()
