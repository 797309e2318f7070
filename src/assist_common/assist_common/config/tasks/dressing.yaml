# Dressing (thesis §1.4). Every key is here; scenario files override some.
dt: 0.1
time_limit_s: 40.0
seed: 0
arm:
  tip: [0.0, 0.0, 0.0]          # A at t = 0 (thesis: origin)
  elbow_angle_deg: 0.0          # alpha
  shoulder_rate: 0.0            # a in xi(t) = xi_max sin(a t), rad/s
  shoulder_amplitude_deg: 15.0  # xi_max
  forearm_length: 0.3
  upper_arm_length: 0.3
  elbow_arc_radius: 0.05        # not given by the thesis (thesis-notes)
  radius: 0.05
ring:
  radius: 0.08
  start_offset: [0.0, 0.029, 0.0]   # X0 = A + offset (static cases)
planner:
  gamma_min: 0.01
  gamma_max: 0.1
  s_a: 0.05
  s_c: 0.4
  s_d: 0.05
  beta_profile: parabola        # beta_2 (eq. 1.29); sigmoid = beta_1 (eq. 1.28)
  beta_max: 0.2
  theta_beta: 220.0
  rate_hz: 100.0
  input_timeout_s: 0.5
  predict_obstacles: true       # arm axis predicted from its stamp to the tick time with its velocity
  filter_person: true           # axis points filtered with their velocities (assist_estimator.person_state)
  person_accel_psd: 0.1         # m^2/s^3, the filter's process noise (chosen from assist eval curves)
  person_speed_prior_mps: 2.0   # m/s, prior std of the arm tip's speed when the filter starts (chosen from assist eval curves)
  rigid_arm: true               # the points' velocities as the rotation about the shoulder fitting them all, while it does
  feed_forward_arm: true        # the arm's own velocity at T added to u (the thesis adds none)
  axis_gain: 15.0               # 1/s, linear pull towards the axis on top of beta (0: beta alone, the thesis)
  end_margin_sigma: 2.0         # done once the ring passed the shoulder by 2 sigma of its estimate (0: s = 1)
  confidence_sigma: 1.0         # corrections towards the estimated axis only beyond 1 sigma of it (0: as if exact; chosen from assist eval)
measurement:
  rate_hz: 30.0
  noise_std_m: 0.0              # m, white noise on every measured axis point
  dropouts: []                  # [[start_s, duration_s], ...]
  latency_s: 0.0                # s, each sample is published this long after its stamp (sample time)
  dropout_prob: 0.0             # each sample lost independently with this probability (seeded by `seed`)
  in_sim: false                 # true: `assist sim` plans on these samples, not on the truth
robot:   # owner: assist_robot (docs/assist_robot.md)
  model: ur5
  base_xyz: [0.3, 0.5, -0.2]
  base_rpy: [0.0, 0.0, 0.0]
  tcp_xyz: [0.0, 0.0, 0.15]
  tcp_rpy: [-1.570796, 0.0, 0.0]   # ring held from its +y side: the wrist stays off the person's arm
  ik_mode: pose
  initial_joints: [1.2004, 4.5511, -1.6054, -1.3749, 1.5708, 2.7712]
  min_clearance_m: 0.02
  tool_radius_m: 0.02
  control_rate_hz: 500.0    # an e-Series driver's rate; null or left out: the model's (ur5: CB3, 125 Hz)
  ssm:                     # speed and separation monitoring of the whole arm (docs/safety.md)
    enabled: true
    reaction_time_s: 0.06    # T_r, s: 30 Hz sensing + transport + control period + the arm's lag
    stop_decel_mps2: 2.0     # a, m/s^2: deceleration (and acceleration) of the arm's points
    intrusion_m: 0.0         # C, m: the capsules already cover body and arm
    uncertainty_m: 0.01      # Z, m: error of the measured parts
    person_margin_mps: 0.05  # m/s added to each part's measured speed toward the arm
