# Scene distribution of `assist eval dressing` (format: assist_bringup/eval/distributions.py).
description: >-
  Elbow angle 0-90 deg and shoulder rate 0-2 rad/s (thesis: 0-1.5), the arm axis measured at
  10-60 Hz with 0-100 ms latency, noise and random losses. Compared: `thesis`, the thesis's loop
  (the newest measured axis as is, the ring pulled by gamma and beta only, done when s reaches 1),
  against `ours` (the axis points filtered with their velocities and predicted to the tick time,
  the arm's velocity at T fed forward, a linear pull towards the axis on top of beta, both acting
  only beyond one standard deviation of the estimate, done once the ring has passed the estimated
  shoulder); gamma and beta are the thesis's in both.
scenario: dynamic_a0                      # alpha 45 deg, X0 = A; both varied below
set:
  measurement.in_sim: true                # the sim's planner sees sampled, delayed, noisy measurements of the arm
  dt: 0.01                                # the planner node's 100 Hz (planner.rate_hz), so 0-100 ms latencies are resolved
vary:
  arm.elbow_angle_deg: {uniform: [0.0, 90.0]}      # alpha (thesis: 0, 45, 90)
  arm.shoulder_rate: {uniform: [0.0, 2.0]}         # a in xi = 15 deg sin(a t), rad/s (thesis: 0..1.5; 1.5 collides)
  measurement.rate_hz: {uniform: [10.0, 60.0]}
  measurement.latency_s: {uniform: [0.0, 0.1]}
  measurement.noise_std_m: {uniform: [0.0, 0.005]}
  measurement.dropout_prob: {uniform: [0.0, 0.1]}
compare:
  name: loop
  options:
    thesis:                                        # the thesis's loop: the latest measured axis as is
      planner.predict_obstacles: false
      planner.filter_person: false
      planner.feed_forward_arm: false
      planner.axis_gain: 0.0
      planner.end_margin_sigma: 0.0
      planner.confidence_sigma: 0.0
    ours:                                          # filtered, predicted, fed forward, past the shoulder
      planner.predict_obstacles: true
      planner.filter_person: true
      planner.feed_forward_arm: true
      planner.axis_gain: 15.0
      planner.end_margin_sigma: 2.0
      planner.confidence_sigma: 1.0
      planner.rigid_arm: true
bins: 5
curves: [arm.shoulder_rate, measurement.latency_s, measurement.rate_hz, arm.elbow_angle_deg]
report_trials: 200
graph_trials: 4
