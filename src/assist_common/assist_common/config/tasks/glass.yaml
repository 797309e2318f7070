# Glass of water (thesis §2.2). Every key is here; scenario files override some.
dt: 0.01                     # s, MPC sample time (not given by the thesis; 0.01 s reproduces its step
                             # response, see the Δt sweep in the report and docs/assist_mpc.md)
time_limit_s: 15.0
seed: 0
glass:
  water_mass: 0.5            # m (eq. 2.26, with the D^2/2 typo read as (D/2)^2)
  glass_mass: 0.25           # M
  pendulum_length: 0.13      # l, water column
  height: 0.15               # h_g
  diameter: 0.07             # D_g
  zeta: 0.005
  damping_c: null            # null: c = 2 zeta m sqrt(g l) = 0.00565; thesis prints 0.57
  start: [0.0, 0.4, 0.3]     # glass position at x = 0 (world)
reference:
  kind: step
  x_final_m: 1.0
  duration_s: 2.5
  rate_hz: 10.0
  hold_s: 5.0
mpc:
  horizon: 5                 # N
  control_horizon: 1         # M
  q_x: 20.0
  q_theta: 1.0
  q_v: 0.0                   # velocity error weight Q_v (ẋ − ṙ)²; 0: the thesis's Q = diag(Q_x, Q_θ)
  r: 0.0
  s: 0.0
  v_max: 0.5
  theta_max: null            # null: atan((h - l)/(D/2)) = 0.5191 rad
  u_max: null
  du_max: null
  slack_weight: 10000.0      # w of w(σ + σ²) on the soft |ẋ|, |θ| limits (exact penalty)
  reference_mode: predicted  # hold: r_m held over the horizon (thesis); predicted: z + v·τ from the
                             # measured hand velocity (bridges the 10 Hz samples; report compares both)
  input_timeout_s: 0.5
  limits: thesis             # thesis: the reference as it comes; fill_level: slowed to
                             # a <= min(margin g tan(theta_max), overshoot/(T_s/2)^2), v <= 0.9 v_max
                             # (assist_mpc/spill_limits.py)
  spill_margin: 0.5          # share of the spill acceleration g*tan(theta_max) the glass may use
  overshoot_m: 0.01          # overshoot the acceleration limit aims at (the MPC brakes ~T_s/2 late)
plant_substeps: 2            # RK4 steps of the nonlinear plant per MPC step (5 ms at dt = 0.01)
robot:   # owner: assist_robot (docs/assist_robot.md)
  model: ur10
  base_xyz: [1.0, 0.0, 0.0]
  base_rpy: [0.0, 0.0, 0.0]
  tcp_xyz: [0.0, 0.0, 0.1]
  tcp_rpy: [3.141593, 0.0, 0.0]
  ik_mode: pose
  initial_joints: [2.61, -0.89, 1.08, -1.76, -1.57, 1.04]
  min_clearance_m: 0.02
  tool_radius_m: 0.04
  control_rate_hz: 500.0    # an e-Series driver's rate; null or left out: the model's (ur10: CB3, 125 Hz)
  ssm:                     # speed and separation monitoring of the whole arm (docs/safety.md)
    enabled: true
    reaction_time_s: 0.13    # T_r, s: 10 Hz sensing (0.1 s) + transport + control + lag (nobody is monitored here)
    stop_decel_mps2: 2.0     # a, m/s^2: deceleration (and acceleration) of the arm's points
    intrusion_m: 0.0         # C, m: the capsules already cover body and arm
    uncertainty_m: 0.01      # Z, m: error of the measured parts
    person_margin_mps: 0.05  # m/s added to each part's measured speed toward the arm
