"""The configuration of ik_node's IK loop (:class:`~assist_robot.tracking.IKTracker`), and
how a task's parameters and ik_node's own make it (no ROS)."""
from __future__ import annotations

from dataclasses import dataclass, field

from .separation import SSMParams

PERSON_MONITORING = ('required', 'off')


@dataclass
class TrackerConfig:
    target_timeout_s: float = 0.5
    twist_timeout_s: float = 0.1
    person_timeout_s: float = 0.4        # a hand at 0.2 m/s moves 8 cm unseen
    joint_states_timeout_s: float = 0.2
    min_clearance_m: float = 0.02
    tool_radius_m: float = 0.02
    period_s: float = 0.002              # control period: the step limit is v_max * period_s
    max_dt_s: float = 0.02               # longest integration step of one tick
    target_lead_max_s: float = 0.02      # the target is carried forward with its twist at most this
    max_lag_rad: float = 0.3
    stall_error_m: float = 0.01
    stall_s: float = 1.0
    max_twist_linear: float = 1.0        # m/s
    max_twist_angular: float = 1.0       # rad/s
    person_max_speed: float = 3.0        # m/s, plausible speed of a measured part
    person_jump_tol_m: float = 0.1       # on top of it: measurement noise
    joint_speed_margin: float = 1.5      # plausible measured joint speed: margin * v_max
    joint_jump_tol_rad: float = 0.01
    seed_after: int = 3
    resume_after: int = 3
    speed_scaling_timeout_s: float = 0.5   # the driver's speed scaling, once heard, at most this old
    replan_tol_m: float = 0.02           # after a restart: a target this close to the arm ends the hold
    person_monitoring: str = 'required'
    predict_person: bool = False         # clearance to the person predicted to the tick time
    person_filter: bool = True           # capsule ends filtered with their velocities (person_motion)
    person_noise_std_m: float = 0.005    # σ of a measured person position [m] (the filter's R)
    person_accel_psd: float = 0.1        # the filter's process noise [m²/s³]
    person_rigid_limb: bool = True       # a hinged part's velocities fitted as one rotation (person_state)
    refresh_period_s: float = 0.01       # the person, its prediction and clearance: at most this old
    ssm: SSMParams | None = field(default_factory=SSMParams)   # None: no speed and separation monitoring

    def __post_init__(self):
        if self.person_monitoring not in PERSON_MONITORING:
            raise ValueError(f'person_monitoring must be one of {", ".join(PERSON_MONITORING)}, '
                             f'got {self.person_monitoring!r}')


def task_config(params, *, period_s: float, target_timeout_s: float = 0.5, person_timeout_s: float = 0.4,
                joint_states_timeout_s: float = 0.2, max_twist_linear: float = 1.0,
                max_twist_angular: float = 1.0, person_monitoring: str = 'required',
                speed_scaling_timeout_s: float = 0.5, replan_tol_m: float = 0.02) -> TrackerConfig:
    """The tracker's configuration for a task's parameters (``robot.*``, the planner's
    ``predict_obstacles`` / ``filter_person`` / ``person_accel_psd`` / ``rigid_arm``, the measurement's noise),
    as ik_node builds it; the keyword arguments are ik_node's own parameters (its defaults)."""
    r = params.robot
    planner = getattr(params, 'planner', None)
    measurement = getattr(params, 'measurement', None) or getattr(getattr(params, 'human', None), 'measurement', None)
    s = r.ssm
    ssm = (SSMParams(s.reaction_time_s, s.stop_decel_mps2, s.intrusion_m, s.uncertainty_m, s.person_margin_mps)
           if s.enabled else None)
    return TrackerConfig(target_timeout_s=target_timeout_s, person_timeout_s=person_timeout_s,
                         joint_states_timeout_s=joint_states_timeout_s, min_clearance_m=r.min_clearance_m,
                         tool_radius_m=r.tool_radius_m, period_s=float(period_s),
                         max_twist_linear=max_twist_linear, max_twist_angular=max_twist_angular,
                         person_monitoring=person_monitoring, speed_scaling_timeout_s=speed_scaling_timeout_s,
                         replan_tol_m=replan_tol_m, predict_person=bool(getattr(planner, 'predict_obstacles', False)), ssm=ssm,
                         person_filter=bool(getattr(planner, 'filter_person', True)),
                         person_noise_std_m=float(getattr(measurement, 'noise_std_m', 0.005)),
                         person_accel_psd=float(getattr(planner, 'person_accel_psd', 0.1)),
                         person_rigid_limb=bool(getattr(planner, 'rigid_arm', True)))
