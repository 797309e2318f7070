# Scene distribution of `assist eval transport` (issue 14; format: assist_common/params/distributions.py).
# There is no tuning of ours distinct from the thesis's here: the comparison is the thesis's own,
# direct imitation (eqs. 2.1-2.4) against the Kalman filter with its Q = 0.1, R = 10 pair.
description: >-
  Tremor sigma 0-2 cm, a dropout of 0-2 s starting anywhere in 1-10 s, hand sampled at 10-60 Hz.
  Compared: the thesis's two methods, direct imitation (eqs. 2.1-2.4) and the Kalman filter with
  its Q = 0.1, R = 10 pair (eqs. 2.15-2.16); there is no tuning of ours distinct from the thesis's.
scenario: tremor_q0.1_r10
set:
  dt: 0.01                                       # the imitation node's 100 Hz (imitation.rate_hz): samples up to 60 Hz resolved
vary:
  hand.noise_std_m: {uniform: [0.0, 0.02]}       # tremor sigma, m and m/s (thesis: 0.01)
  hand.dropout_start_s: {uniform: [1.0, 10.0]}   # s; the path lasts 13 s
  hand.sample_rate_hz: {uniform: [10.0, 60.0]}   # measurement rate (thesis: 10 Hz)
dropout_s: {uniform: [0.0, 2.0]}                 # dropout length, s (thesis: 10 samples = 1 s)
compare:
  name: method
  options:
    direct: {imitation.mode: direct}
    kalman: {imitation.mode: kalman}
bins: 5
curves: [hand.noise_std_m, dropout_s, hand.sample_rate_hz]
report_trials: 150
graph_trials: 2
