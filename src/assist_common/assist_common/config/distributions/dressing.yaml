# Scene distribution of `assist eval dressing` (issue 14; format: assist_common/params/distributions.py).
description: >-
  Elbow angle 0-90 deg and shoulder rate 0-2 rad/s (thesis: 0-1.5), the arm axis measured at
  10-60 Hz with 0-100 ms latency, noise and random losses. Compared: `latest`, the thesis's loop
  (the newest measured axis as is), against `predicted`, ours (the axis's motion fed forward to
  the tick time); the planner's parameters are the thesis's in both (no other tuning of ours).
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
  name: prediction
  options:
    latest: {planner.predict_obstacles: false}     # the thesis's loop: the latest measured axis as is
    predicted: {planner.predict_obstacles: true}   # ours: the axis's motion fed forward to the tick time
bins: 5
curves: [arm.shoulder_rate, measurement.latency_s, measurement.rate_hz, arm.elbow_angle_deg]
report_trials: 200
graph_trials: 4
