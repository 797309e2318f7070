"""The escape loop for the aligned case (thesis §1.2.1, eqs. 1.9–1.10), step-size independent.

Thesis rule (Δt = 0.1 s): if for k consecutive iterations ‖X_i − X_{i−1}‖ < r·γ_min·Δt,
add u_esc = g·γ_max·p (g = 0.5). ‖X_i − X_{i−1}‖/Δt is the speed, so the test
becomes |u| < r·γ_min [m/s] at any step, and "k iterations" becomes a time window
T_wait = k·Δt_ref [s] (Δt_ref = 0.1 s, the thesis's step): at Δt = 0.1 s this is exactly
the thesis's rule; at 0.01 s it waits the same 1 s (100 iterations), not 0.1 s.

Open points decided here (thesis-notes):
- p is the unit normal of the plane through X, the dominant obstacle C (largest β) and
  B: p = (C − X) × (B − X) / ‖·‖. When X, C and B are collinear the plane is undefined
  (exactly the aligned case), so p = v × z_world (v × x_world if v ∥ z), v = (B − X)/‖B − X‖.
  If the obstacle's velocity is known and p points along it, p is flipped, so X never
  escapes into the obstacle's direction of motion (the concern of §1.2.1).
- The escape stops as soon as the fields alone move X at γ_min or faster (X has left
  the equilibrium), or after ``max_s`` seconds; the stall timer then restarts.
- p is fixed at activation and ``activations`` counts activations.
"""
from __future__ import annotations

from . import vec3
from .vec3 import Vec

_Z: Vec = (0.0, 0.0, 1.0)
_X: Vec = (1.0, 0.0, 0.0)


def escape_direction(x: Vec, c: Vec, b: Vec, c_vel: Vec | None = None, tol: float = 1e-6) -> Vec:
    """Unit escape direction p of eq. 1.10 (see module doc); x = end-effector, c = obstacle centre, b = goal."""
    cx, bx = vec3.sub(c, x), vec3.sub(b, x)
    n = vec3.cross(cx, bx)
    if vec3.norm(n) <= tol * max(vec3.norm(cx) * vec3.norm(bx), 1e-12):
        v = vec3.unit(bx, _X)
        n = vec3.cross(v, _Z)
        if vec3.norm(n) < 1e-3:
            n = vec3.cross(v, _X)
    p = vec3.unit(n)
    if c_vel is not None and vec3.dot(p, c_vel) > 0.0:
        p = vec3.scale(p, -1.0)
    return p


class EscapeLoop:
    """State of the escape loop. Call :meth:`update` once per step (see module doc).

    ``stall_speed`` = r·γ_min [m/s]; ``wait_s`` = k·Δt_ref [s]; ``release_speed`` = γ_min
    [m/s]; ``speed`` = g·γ_max [m/s]; ``max_s`` [s] bounds one escape. In the parameter
    schema (``planner.*``): r = ``escape_r``, k = ``escape_k``, Δt_ref = ``escape_ref_dt``,
    g = ``escape_gain``, γ_min/γ_max = ``gamma_min``/``gamma_max``, max_s = ``escape_max_s``
    (see :meth:`assist_planner.feeding_controller.FeedingConfig.from_params`).
    """

    __slots__ = ('stall_speed', 'wait_s', 'release_speed', 'speed', 'max_s',
                 'stalled_for', 'active', 'active_for', 'direction', 'activations')

    def __init__(self, stall_speed: float, wait_s: float, release_speed: float, speed: float,
                 max_s: float):
        self.stall_speed, self.wait_s = stall_speed, wait_s
        self.release_speed, self.speed, self.max_s = release_speed, speed, max_s
        self.reset()

    def reset(self) -> None:
        self.stalled_for = 0.0
        self.active = False
        self.active_for = 0.0
        self.direction: Vec = vec3.ZERO
        self.activations = 0

    def update(self, last_speed: float, field_speed: float, dt: float, direction) -> Vec:
        """Escape velocity to add this step [m/s] (zero when inactive).

        ``last_speed``: speed of the previous step, ‖X_i − X_{i−1}‖/Δt; ``field_speed``: |u|
        of the fields alone now; ``direction``: callable returning p, called on activation."""
        if self.active:
            self.active_for += dt
            if field_speed >= self.release_speed or self.active_for > self.max_s:
                self.active = False
                self.stalled_for = 0.0
                return vec3.ZERO
            return vec3.scale(self.direction, self.speed)
        if last_speed < self.stall_speed:          # eq. 1.9, as a speed: |u| < r·γ_min
            self.stalled_for += dt
        else:
            self.stalled_for = 0.0
        if self.stalled_for >= self.wait_s - 1e-9:   # "for k iterations" of eq. 1.9
            self.active = True
            self.active_for = 0.0
            self.activations += 1
            self.direction = direction()
            return vec3.scale(self.direction, self.speed)   # eq. 1.10: u = escape_gain·γ_max·p
        return vec3.ZERO
