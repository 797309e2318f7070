# Scene distribution of `assist eval feeding` (format: assist_bringup/eval/distributions.py).
# Every trial starts from `scenario`, draws each `vary` key and the `hands` factor from streams
# of its own (seeded by seed, scene, name), applies the compared option, then `set` (fixed keys win).
description: >-
  Hands (0-2) placed uniformly in a box around A-B and moving along z (eq. 1.23) at a drawn peak
  speed and frequency, measured at 10-60 Hz with 0-100 ms latency, noise and random losses.
  Compared: `thesis`, the thesis's loop exactly (the planner acts on the newest measurement as if it
  had no age, the field alone with its escape loop), against `ours` (each obstacle predicted from
  its stamp to the tick time with its measured twist, the hands through a constant-velocity
  Kalman filter first; a detour path around the hands and the head
  when the straight one is blocked, followed by the same field, with a floor on progress; a hold at
  a goal inside a hand's keep-out, following the hold point, and an entry at 10 cm/s into it
  while it is free, a hand near it or blocking it less than 5 s ago, and no hand closes on the
  spoon; the velocity toward a nearby hand or the head capped; all of it
  for the spoon holder and flange rigid with the spoon, not the spoon point alone). The field
  parameters are the thesis's in both.
scenario: no_obstacles
set:
  human.measurement.in_sim: true          # the sim's planner sees sampled, delayed, noisy measurements
  dt: 0.01                                # the planner node's 100 Hz (planner.rate_hz), so 0-100 ms latencies are resolved
vary:                                     # the sensing model
  human.measurement.rate_hz: {uniform: [10.0, 60.0]}      # Hz, a camera's range
  human.measurement.latency_s: {uniform: [0.0, 0.1]}      # s, from capture to the planner
  human.measurement.noise_std_m: {uniform: [0.0, 0.005]}  # m, white noise on positions (and m/s on twists)
  human.measurement.dropout_prob: {uniform: [0.0, 0.1]}   # probability that a sample is lost
hands:
  count: {integers: [0, 2]}               # hands put in the way (right, then left); the others rest beside the torso
  box_margin_m: [0.1, 0.05, 0.1]          # centres uniform in the box around A-B, padded this much per axis (x, y, z)
  speed_mps: {uniform: [0.0, 0.3]}        # peak vertical speed a*f of eq. 1.23 (thesis f1..f4 at a = 0.1 m: 0.1..0.4)
  frequency: {uniform: [1.0, 4.0]}        # f, rad/s (thesis: 1..4); a = v / f <= 0.3 m
compare:                                  # paired: each scene runs both options
  name: prediction
  options:
    thesis: {planner.predict_obstacles: false, planner.detour: false, planner.approach_limit: false, planner.hand_filter: none}
    ours: {planner.predict_obstacles: true, planner.detour: true, planner.approach_limit: true, planner.hand_filter: kalman, planner.tool_body: true, planner.entry_memory_s: 5.0, planner.hold_follow: true, planner.entry_speed_mps: 0.1, planner.detour_hysteresis: 0.1, planner.block_release_m: 0.006}
bins: 5
curves: [hands.speed_mps, human.measurement.latency_s, human.measurement.rate_hz, hands.ab_clearance_m]
report_trials: 600
graph_trials: 4
