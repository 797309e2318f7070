# Scene distribution of `assist eval transport` (format: assist_bringup/eval/distributions.py).
description: >-
  Tremor sigma 0-2 cm, a dropout of 0-2 s starting anywhere in 1-10 s, hand sampled at 10-60 Hz,
  carried with a coupled partner (human_sim/box_partner.py: feels the box pull beyond 2-3 cm and
  stops 0.15-0.25 s later). Compared: the thesis's two methods, direct imitation (eqs. 2.1-2.4) and
  the Kalman filter following its constant-velocity prediction through the dropout (eqs. 2.15-2.16),
  against ours, the same filter with the blind travel bounded (estimator/blind_motion.py).
scenario: tremor_q0.1_r10
set:
  dt: 0.01                                       # the imitation node's 100 Hz (imitation.rate_hz): samples up to 60 Hz resolved
  hand.partner.model: coupled                    # the box couples the hands (README: which partner)
vary:
  hand.noise_std_m: {uniform: [0.0, 0.02]}       # tremor sigma, m and m/s (thesis: 0.01)
  hand.dropout_start_s: {uniform: [1.0, 10.0]}   # s; the path lasts 13 s
  hand.sample_rate_hz: {uniform: [10.0, 60.0]}   # measurement rate (thesis: 10 Hz)
  hand.partner.feel_m: {uniform: [0.02, 0.03]}   # box pull the partner feels, m
  hand.partner.reaction_s: {uniform: [0.15, 0.25]} # haptic reaction time, s
dropout_s: {uniform: [0.0, 2.0]}                 # dropout length, s (thesis: 10 samples = 1 s)
compare:
  name: method
  options:
    direct: {imitation.mode: direct}
    kalman: {imitation.mode: kalman}
    ours: {imitation.mode: kalman, imitation.blind.model: bounded}
bins: 5
curves: [hand.noise_std_m, dropout_s, hand.sample_rate_hz]
report_trials: 150
graph_trials: 2
