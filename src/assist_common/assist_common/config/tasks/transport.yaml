# Box co-transport (thesis §2.1). Every key is here; scenario files override some.
dt: 0.1
time_limit_s: 30.0
seed: 0
hand:
  start: [0.0, 0.0, 0.0]                   # eq. 2.5
  legs: [[0.0, 0.0, 0.7], [0.5, 0.0, 0.0], [0.0, 0.0, -0.1]]   # §2.1.1
  speed: 0.1
  sample_rate_hz: 10.0                     # one sample per thesis Δt
  noise_std_m: 0.0                         # tremor sigma (eq. 2.21), m and m/s
  dropout_start_s: 9.0                     # on the horizontal leg (7 s .. 12 s)
  dropout_samples: 0
  size: 0.1                                # l_h
  partner:                                 # who holds the other end (human_sim/box_partner.py)
    model: scripted                        # scripted: walks the path whatever the robot does (thesis);
                                           # coupled: feels the box pull and stops
    feel_m: 0.03                           # box pull felt beyond this end-effector error, m
    reaction_s: 0.25                       # haptic reaction time, s
    decel_mps2: 1.0                        # how hard the partner stops and starts again, m/s^2
box:
  size: 0.2                                # l_b
  offset: [0.0, 0.25, 0.0]                 # o = l_b + 0.5 l_h across the box (thesis-notes)
kf:
  q: 0.0
  r: 0.0
  p0: 1.0
  measure: position_velocity               # H = I as in the thesis
  gate_sigma: 5.0
  lost_after_s: 2.0                        # no accepted sample for this long -> track lost
  q_ref_dt_s: 0.1                          # Q = q*I per 0.1 s (the thesis step); scales with dt
  max_consecutive_rejections: 5            # gated samples in a row -> restart the track
imitation:
  mode: direct
  rate_hz: 100.0
  input_timeout_s: 0.5
  settle_s: 0.5                            # window for "placed" (mean end-effector position)
  tolerance_final_m: 0.02
  tolerance_max_m: 0.1                     # half the box side
  blind:                                   # while the hand is not measured (kalman mode; estimator/blind_motion.py)
    model: constant_velocity               # the thesis: the prediction, as long as the track lasts
    after_s: 0.15                          # bounded: no sample for this long is blind
    travel_m: 0.01                         # bounded: box travel allowed blind, m
    decel_mps2: 1.0                        # bounded: then to rest at this deceleration, m/s^2
robot:   # owner: assist_robot (docs/assist_robot.md)
  model: ur10
  base_xyz: [0.25, 0.55, 0.0]
  base_rpy: [0.0, 0.0, 0.0]
  tcp_xyz: [0.0, 0.0, 0.1]
  tcp_rpy: [3.141593, 0.0, 0.0]
  ik_mode: pose
  initial_joints: [1.3093, -1.9214, -2.3195, 2.6701, -1.5708, -0.2615]
  min_clearance_m: 0.02
  tool_radius_m: 0.03
  control_rate_hz: 500.0    # an e-Series driver's rate; null or left out: the model's (ur10: CB3, 125 Hz)
  ssm:                     # speed and separation monitoring of the whole arm (docs/safety.md)
    enabled: true
    reaction_time_s: 0.13    # T_r, s: 10 Hz sensing (0.1 s) + transport + control period + the arm's lag
    stop_decel_mps2: 2.0     # a, m/s^2: deceleration (and acceleration) of the arm's points
    intrusion_m: 0.0         # C, m: the capsules already cover body and arm
    uncertainty_m: 0.01      # Z, m: error of the measured parts
    person_margin_mps: 0.05  # m/s added to each part's measured speed toward the arm
