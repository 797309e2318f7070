"""Denavit-Hartenberg tables of the arms, and their forward kinematics (numpy only).

Standard (distal) DH convention, one row per joint i = 1..6:

    T_{i-1,i} = Rz(theta_i) . Tz(d_i) . Tx(a_i) . Rx(alpha_i),   theta_i = q_i + offset_i

and T_base,flange = T_01 T_12 ... T_56 [m, rad]. The UR rows are Universal
Robots' published "DH parameters for calculations of kinematics"; the thesis
rows are Table 1.2 (feeding) and Table 2.1 (box co-transport). This module is
the independent reference the Pinocchio models are checked against.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

HALF_PI = math.pi / 2


@dataclass(frozen=True)
class DHRow:
    d: float       # m, along z_{i-1}
    a: float       # m, along x_i
    alpha: float   # rad, about x_i
    offset: float = 0.0  # rad, added to q_i


def _ur(d1: float, a2: float, a3: float, d4: float, d5: float, d6: float) -> tuple[DHRow, ...]:
    return (DHRow(d1, 0.0, HALF_PI), DHRow(0.0, a2, 0.0), DHRow(0.0, a3, 0.0),
            DHRow(d4, 0.0, HALF_PI), DHRow(d5, 0.0, -HALF_PI), DHRow(d6, 0.0, 0.0))


#: DH tables by model name (UR: universal-robots.com "DH parameters", CB3 and e-series).
DH_TABLES: dict[str, tuple[DHRow, ...]] = {
    'ur3': _ur(0.1519, -0.24365, -0.21325, 0.11235, 0.08535, 0.0819),
    'ur5': _ur(0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
    'ur10': _ur(0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922),
    'ur5e': _ur(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996),
    # Thesis Table 1.2 (feeding): a customised Puma-560-like arm.
    'thesis_feeding': (DHRow(0.0, 0.0, HALF_PI), DHRow(0.0, 0.3251, 0.0),
                       DHRow(0.05, 0.0203, -HALF_PI), DHRow(0.3251, 0.0, HALF_PI),
                       DHRow(0.0, 0.0, -HALF_PI), DHRow(0.0, 0.0, 0.0)),
    # Thesis Table 2.1 (co-transport): the same structure with 0.5 m links.
    'thesis_transport': (DHRow(0.0, 0.0, HALF_PI), DHRow(0.0, 0.5, 0.0),
                         DHRow(0.01, 0.0203, -HALF_PI), DHRow(0.5, 0.0, HALF_PI),
                         DHRow(0.0, 0.0, -HALF_PI), DHRow(0.0, 0.0, 0.0)),
}


def dh_transform(theta: float, row: DHRow) -> np.ndarray:
    """4x4 homogeneous transform Rz(theta) Tz(d) Tx(a) Rx(alpha)."""
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa = math.cos(row.alpha), math.sin(row.alpha)
    return np.array([[ct, -st * ca, st * sa, row.a * ct],
                     [st, ct * ca, -ct * sa, row.a * st],
                     [0.0, sa, ca, row.d],
                     [0.0, 0.0, 0.0, 1.0]])


def dh_fk(table: tuple[DHRow, ...], q) -> np.ndarray:
    """T_base,flange (4x4) for joint positions q [rad]."""
    t = np.eye(4)
    for qi, row in zip(q, table):
        t = t @ dh_transform(float(qi) + row.offset, row)
    return t


def dh_reach(table: tuple[DHRow, ...]) -> float:
    """An upper bound of the flange's distance from the shoulder, m: sum of |a| and
    |d| after the first joint (the arm fully stretched)."""
    return float(sum(abs(r.a) for r in table) + sum(abs(r.d) for r in table[1:]))
