"""Building blocks shared by the task parameter models.

All models forbid unknown keys, reject NaN and infinity, and are strict about
types (a string is never silently turned into a number). Units are SI: metres,
seconds, radians unless a key's name says otherwise (``_deg``, ``_hz``).
"""
from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..ur_models import driver_rate_hz

Finite = Annotated[float, Field(allow_inf_nan=False)]
Vec3 = Annotated[list[Finite], Field(min_length=3, max_length=3)]
PositiveFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
#: A control loop's rate [Hz], above 0 and at most 2 kHz.
RateHz = Annotated[float, Field(gt=0.0, le=2000.0, allow_inf_nan=False)]


class Strict(BaseModel):
    """Base for every parameter block: strict types, no extra keys, no NaN."""

    model_config = ConfigDict(extra='forbid', strict=True, allow_inf_nan=False,
                              validate_assignment=True)


class SpeedBand(Strict):
    """The speed band of a field planner: gamma runs from gamma_min to gamma_max [m/s] along
    the path (eqs. 1.5, 1.25), so gamma_min must lie below gamma_max."""

    gamma_min: PositiveFloat
    gamma_max: PositiveFloat

    @model_validator(mode='after')
    def _band_ordered(self) -> 'SpeedBand':
        if self.gamma_min >= self.gamma_max:
            raise ValueError(f'gamma_min ({self.gamma_min}) must be below gamma_max ({self.gamma_max})')
        return self


class Sphere(Strict):
    """A sphere in the world frame."""

    center: Vec3
    radius: PositiveFloat


class Measurement(Strict):
    """How a stream is 'measured': rate, white noise, dropouts and delay.

    ``dropouts`` is a list of ``[start_s, duration_s]`` windows (task time) in
    which no measurement is published. ``latency_s``: each sample is published
    (seen) this long after its stamp, the time it was taken. ``dropout_prob``:
    each sample is lost independently with this probability (seeded by the
    scenario's ``seed``). ``in_sim``: false (default) — ``assist sim`` gives the
    planner the ground truth at every step, as the thesis; true — the sim's
    planner sees what human_sim would publish: samples at ``rate_hz`` with
    ``noise_std_m``, ``dropouts``, ``dropout_prob``, delayed by ``latency_s``,
    stamped at sample time. The graph always measures.
    """

    rate_hz: Annotated[float, Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
    noise_std_m: NonNegFloat
    dropouts: list[Annotated[list[NonNegFloat], Field(min_length=2, max_length=2)]] = []
    latency_s: NonNegFloat = 0.0
    dropout_prob: Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)] = 0.0
    in_sim: bool = False


class SeparationMonitoring(Strict):
    """Speed and separation monitoring of the whole arm in ik_node (owner: assist_robot;
    the formula in ``assist_robot/separation.py`` and docs/safety.md). ``enabled``: the
    speed of every link toward every person part is bounded so the arm can stop (or back
    away) before contact; a part approaching faster makes the arm back away.
    ``reaction_time_s`` T_r (sensing period and latency, transport, control, the arm's lag),
    ``stop_decel_mps2`` a (the deceleration and acceleration the arm's points are known to
    reach), ``intrusion_m`` C, ``uncertainty_m`` Z, ``person_margin_mps`` added to each
    part's measured speed toward the arm.
    """

    enabled: bool = True
    reaction_time_s: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)] = 0.06
    stop_decel_mps2: Annotated[float, Field(gt=0.0, le=50.0, allow_inf_nan=False)] = 2.0
    intrusion_m: Annotated[float, Field(ge=0.0, le=0.2, allow_inf_nan=False)] = 0.0
    uncertainty_m: Annotated[float, Field(ge=0.0, le=0.2, allow_inf_nan=False)] = 0.01
    person_margin_mps: Annotated[float, Field(ge=0.0, le=3.0, allow_inf_nan=False)] = 0.05


class RobotPlacement(Strict):
    """Which arm model runs the task and where its base sits (owner: assist_robot).

    ``base_xyz`` [m] and ``base_rpy`` [rad] place ``base_link`` in ``world`` (fixed
    joint); ``tcp_xyz`` [m] and ``tcp_rpy`` [rad] place the tool point (spoon tip,
    ring centre, gripper centre, glass) in ``tool0``. ``initial_joints`` [rad, UR
    joint order] seeds the IK for the start pose. ``ik_mode``: ``position`` (3-D
    target, orientation free) or ``pose`` (6-D). Below ``min_clearance_m`` between
    the arm and the person the robot holds. ``tool_radius_m``: capsule of the tool
    (tool0 -> tcp) for that clearance. ``ssm``: :class:`SeparationMonitoring`.
    ``control_rate_hz``: ik_node's loop and the mock driver's; left out, the rate the UR
    driver runs the model at (:mod:`assist_common.ur_models`: CB3 125 Hz, e-Series 500 Hz).
    """

    model: Annotated[str, Field(pattern=r'^(ur3|ur5|ur5e|ur10|thesis_feeding|thesis_transport)$')]
    base_xyz: Vec3
    base_rpy: Vec3
    tcp_xyz: Vec3
    tcp_rpy: Vec3
    ik_mode: Annotated[str, Field(pattern=r'^(position|pose)$')]
    initial_joints: Annotated[list[Finite], Field(min_length=6, max_length=6)]
    min_clearance_m: NonNegFloat
    tool_radius_m: Annotated[float, Field(ge=0.0, le=0.2, allow_inf_nan=False)]
    control_rate_hz: Annotated[float, Field(gt=0.0, le=1000.0, allow_inf_nan=False)]
    ssm: SeparationMonitoring = Field(default_factory=SeparationMonitoring)

    @model_validator(mode='before')
    @classmethod
    def _rate_of_the_arm(cls, data):
        """``control_rate_hz`` left out (or null): the rate the UR driver runs the model's
        generation at (:func:`assist_common.ur_models.driver_rate_hz`: CB3 125 Hz, e-Series
        500 Hz)."""
        if isinstance(data, dict) and data.get('control_rate_hz') is None:
            model = data.get('model')
            try:
                rate = driver_rate_hz(model) if isinstance(model, str) else None
            except ValueError:
                rate = None          # the model's own error names the key
            if rate is not None:
                data = {**data, 'control_rate_hz': rate}
        return data


class TaskCommon(Strict):
    """Keys every task has."""

    dt: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False)]
    time_limit_s: PositiveFloat
    seed: Annotated[int, Field(ge=0)]
