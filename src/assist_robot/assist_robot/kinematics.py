"""Pinocchio model of a task's arm: forward kinematics, Jacobian, manipulability.

``RobotModel.for_task(task, params)`` builds the arm from ``params.robot``
(model, base pose, tcp) through the same URDF that ``/robot_description``
carries, so any tool computing FK from ``/joint_states`` gets the same tcp.

- ``tcp_pose(q)`` -> (p [m], R) of ``tcp`` in ``world``; ``tcp_position(q)``.
- ``jacobian(q)`` -> 6x6 J with [v; w] = J qdot, v the tcp's linear velocity and
  w the angular velocity, both in world axes (LOCAL_WORLD_ALIGNED).
- ``manipulability(J)`` = sqrt(det(J J^T)) (Yoshikawa), 0 at a singularity.
- ``capsule_points(q)`` -> the joint origins along the chain (and tool0, tcp):
  the axes of the link capsules used for the whole-arm clearance.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from .urdf import JOINT_NAMES, LINK_RADIUS, LIMITS, JointLimits, robot_urdf

#: Frames whose origins are the capsule end points, in chain order.
CHAIN_FRAMES: tuple[str, ...] = ('base_link', 'shoulder_pan_joint', 'shoulder_lift_joint', 'elbow_joint',
                                 'wrist_1_joint', 'wrist_2_joint', 'wrist_3_joint', 'tool0', 'tcp')


@dataclass
class RobotModel:
    name: str
    urdf: str
    model: pin.Model
    data: pin.Data
    tcp_id: int
    limits: JointLimits
    link_radius: float
    chain_ids: list[int] = field(default_factory=list)
    shoulder_world: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_urdf(cls, name: str, urdf: str) -> 'RobotModel':
        model = pin.buildModelFromXML(urdf)
        names = tuple(model.names[1:])
        if names != JOINT_NAMES:
            raise ValueError(f'{name}: joints {names} are not the UR driver joints {JOINT_NAMES}')
        data = model.createData()
        chain = [model.getFrameId(f) for f in CHAIN_FRAMES]
        rm = cls(name, urdf, model, data, model.getFrameId('tcp'), LIMITS[name],
                 LINK_RADIUS[name], chain)
        pts = rm.capsule_points(np.zeros(6))
        rm.shoulder_world = pts[2].copy()     # shoulder_lift axis origin: fixed w.r.t. q
        return rm

    @classmethod
    def build(cls, name: str, base_xyz=(0, 0, 0), base_rpy=(0, 0, 0), tcp_xyz=(0, 0, 0),
              tcp_rpy=(0, 0, 0)) -> 'RobotModel':
        t = lambda v: tuple(float(x) for x in v)  # noqa: E731
        return cls.from_urdf(name, robot_urdf(name, t(base_xyz), t(base_rpy), t(tcp_xyz), t(tcp_rpy)))

    @classmethod
    def for_task(cls, task: str, params) -> 'RobotModel':
        """From a task's parameters (``params.robot``: a RobotPlacement)."""
        r = params.robot
        return cls.build(r.model, r.base_xyz, r.base_rpy, r.tcp_xyz, r.tcp_rpy)

    # -- kinematics -------------------------------------------------------
    def _fk(self, q) -> None:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))

    def frame_pose(self, q, frame: str) -> tuple[np.ndarray, np.ndarray]:
        self._fk(q)
        m = self.data.oMf[self.model.getFrameId(frame)]
        return m.translation.copy(), m.rotation.copy()

    def tcp_pose(self, q) -> tuple[np.ndarray, np.ndarray]:
        """(position [m], rotation matrix) of ``tcp`` in ``world``."""
        self._fk(q)
        m = self.data.oMf[self.tcp_id]
        return m.translation.copy(), m.rotation.copy()

    def tcp_position(self, q) -> np.ndarray:
        return self.tcp_pose(q)[0]

    def tcp_positions(self, qs) -> np.ndarray:
        """(n, 3) tcp positions for (n, 6) joint positions (for metrics from /joint_states)."""
        return np.array([self.tcp_position(q) for q in np.atleast_2d(qs)])

    def jacobian(self, q) -> np.ndarray:
        """6x6 tcp Jacobian [v; w] in world axes (also updates the frame placements)."""
        q = np.asarray(q, float)
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        return pin.getFrameJacobian(self.model, self.data, self.tcp_id, pin.LOCAL_WORLD_ALIGNED)

    def capsule_points(self, q) -> np.ndarray:
        """(9, 3): base_link, the origins of the six joints, tool0 and tcp in ``world``, m."""
        self._fk(q)
        return np.array([self.data.oMf[i].translation for i in self.chain_ids])

    @property
    def reach(self) -> float:
        """An upper bound of |tcp - shoulder| over all q, m: the summed lengths of the
        chain segments from the shoulder_lift origin to the tcp (triangle inequality).
        A target farther than this from :attr:`shoulder_world` is out of the workspace."""
        pts = self.capsule_points(np.zeros(6))
        return float(np.linalg.norm(np.diff(pts[2:], axis=0), axis=1).sum())

    def clamp(self, q) -> np.ndarray:
        return np.clip(q, self.limits.lower, self.limits.upper)


def manipulability(jac: np.ndarray) -> float:
    """Yoshikawa's measure sqrt(det(J J^T)); units m^3/rad^3-ish for [v; w] rows."""
    return float(np.sqrt(max(np.linalg.det(jac @ jac.T), 0.0)))


def rotation_matrix(quat_xyzw) -> np.ndarray:
    """3x3 rotation of a (near-)unit quaternion (x, y, z, w), normalised first, as scipy's
    ``Rotation.from_quat`` gives it; Pinocchio's Eigen quaternion costs a tenth of scipy's per
    sample, which counts in ik_node's 500 Hz input path."""
    return pin.Quaternion(np.asarray(quat_xyzw, float)).normalized().toRotationMatrix()
