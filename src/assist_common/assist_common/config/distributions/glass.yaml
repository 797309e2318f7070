# Scene distribution of `assist eval glass` (format: assist_bringup/eval/distributions.py).
description: >-
  Smooth (quintic) moves to a final position of 0.5-2 m peaking at 0.3-1.5 m/s, the hand sampled
  at 10-60 Hz, the glass filled to 10-14.5 cm of its 15 cm (the MPC's tilt limit follows the fill
  level). Compared: the thesis's tuning, the reference held at the last sample over the horizon
  (`hold`) and tracked as it comes, against ours, the reference predicted from the measured hand
  velocity (`predicted`, docs/assist_mpc.md) and slowed to the limits the fill level allows
  (`mpc.limits: fill_level`, assist_mpc/spill_limits.py), with the glass's velocity error
  weighed against the reference's rate (`mpc.q_v`, damping the closed loop's low mode); the
  position and tilt weights and the horizons are the thesis's in both.
scenario: slow
set:
  time_limit_s: 25.0                             # the slowest move lasts 12.5 s, then settles
vary:
  reference.x_final_m: {uniform: [0.5, 2.0]}     # final position, m (thesis: 1 and 2)
  reference.rate_hz: {uniform: [10.0, 60.0]}     # measurement rate of the hand (thesis: 10 Hz)
  glass.pendulum_length: {uniform: [0.10, 0.145]} # fill level: water column l, m (thesis 0.13; rim at 0.15: spill angle 0.96 .. 0.14 rad)
reference_peak_speed_mps: {uniform: [0.3, 1.5]}  # quintic move peaking at this speed (thesis: 0.47 slow, 1.5 fast)
compare:
  name: tuning
  options:
    thesis: {mpc.reference_mode: hold}
    ours: {mpc.reference_mode: predicted, mpc.limits: fill_level, mpc.q_v: 10.0}
bins: 4
curves: [reference_peak_speed_mps, glass.pendulum_length, reference.rate_hz]
report_trials: 100
graph_trials: 2
