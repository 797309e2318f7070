# Feeding (thesis §1.3). Every key is here; scenario files override some.
# Frame `world`: origin at the person's seat, +y in front of the person, +z up.
dt: 0.1                  # s, Euler step of the planner in `assist sim` (thesis Δt)
time_limit_s: 40.0       # s, give up after this
seed: 0
human:
  head: {center: [0.0, 0.0, 0.6], radius: 0.1}          # Table 1.1
  torso: {base_center: [0.0, 0.0, 0.0], radius: 0.1, length: 0.5}
  right_hand:            # resting beside the torso, far from A-B (§1.3.5)
    center: [0.35, 0.0, 0.2]
    radius: 0.075
    motion: {kind: static, amplitude_m: 0.0, frequency: 0.0}
  left_hand:
    center: [-0.35, 0.0, 0.2]
    radius: 0.075
    motion: {kind: static, amplitude_m: 0.0, frequency: 0.0}
  measurement:
    rate_hz: 30.0
    noise_std_m: 0.0       # m, white noise on every measured position/velocity
    dropouts: []           # [[start_s, duration_s], ...]: nothing measured in these windows
    latency_s: 0.0         # s, each sample is published this long after its stamp (sample time)
    dropout_prob: 0.0      # each sample lost independently with this probability (seeded by `seed`)
    in_sim: false          # true: `assist sim` plans on these samples (rate, noise, losses, latency), not on the truth
path:
  start: [0.0, 0.7, 0.3]   # A, food on the table
  goal: [0.0, 0.18, 0.6]   # B, 8 cm in front of the mouth
  tolerance_m: 0.004       # b
planner:
  gamma_min: 0.02          # m/s (text; Table 1.3 says 0.01, see thesis-notes)
  gamma_max: 0.1           # m/s
  s_a: 0.25
  s_c: 0.5
  beta_max: 0.2            # m/s
  theta_beta: 44.0         # 1/m
  w_eps: 200000.0          # 1/(m^2 s)... eps(x) = 1/|W x^3| in m/s with x in m
  escape_k: 10
  escape_r: 0.3
  escape_gain: 0.5         # escape speed = escape_gain * gamma_max
  escape_ref_dt: 0.1       # s: "k iterations" = k * escape_ref_dt at any dt (thesis dt)
  escape_max_s: 2.0        # s: one escape lasts at most this (ends earlier once fields move X at gamma_min)
  eps_cap: 1.0             # m/s: epsilon capped (> gamma_max + 2 beta_max)
  head_step_fraction: 0.5  # one Euler step covers at most half the clearance from the head
  rate_hz: 100.0
  input_timeout_s: 0.5
  use_tracker: false
  predict_obstacles: true  # hands/head predicted from their stamp to the tick time (measured twist, or the tracker's)
  detour: false            # ours: path around the hands when the straight one is blocked, progress floor, hold at a blocked goal
  keepout_margin_m: 0.05   # m: the detour keeps this far beyond the hands' and head's radii
  detour_replan_s: 0.1     # s: the detour path is planned again at least this often
  detour_hysteresis: 0.1   # the followed path stays unless blocked or 1.1 times as long as a new one
  block_release_m: 0.006   # m: a blocked goal is free again this far beyond the hand's keep-out
  hold_standoff_m: 0.01    # m: at a blocked goal the spoon waits this far beyond the hand's keep-out
  entry_speed_mps: 0.1     # m/s: floor on progress into a contested free goal (<= gamma_min: none)
  entry_memory_s: 5.0      # s: a free goal stays contested this long after a hand blocked it
  hold_follow: true        # the hold point at a blocked goal followed at up to entry_speed_mps, not gamma
  approach_limit: false    # ours: velocity toward a hand/head capped at (d - robot.min_clearance_m) / approach_tau_s
  approach_tau_s: 0.25     # s
  tool_body: false         # ours: field, approach limit and detour act on the part of the arm rigid with the spoon
  tool_body_points_m: [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.2823, 0.0, 0.0]]  # m: spoon -> tool0 -> wrist 3 (robot.tcp_xyz, the UR5's d6), world axes
  tool_body_radii_m: [0.01, 0.06]   # m: the holder (robot.tool_radius_m) and the flange link (the UR5's link radius)
  hand_filter: none        # none | kalman: the hands through a constant-velocity Kalman filter
  hand_filter_q: 0.1       # m^2/s^3: acceleration noise density of the filter's model
  hand_filter_r: 0.000025  # measurement variance (5 mm)^2
robot:   # owner: assist_robot (docs/assist_robot.md)
  model: ur5
  base_xyz: [0.6, 0.44, 0.3]     # beside the table, outside the box the hands move in (docs/assist_robot.md)
  base_rpy: [0.0, 0.0, 0.0]
  tcp_xyz: [0.0, 0.0, 0.2]     # a 20 cm spoon holder on the flange
  tcp_rpy: [-1.570796, 1.570796, 0.0]    # spoon frame: at the target's identity orientation the holder points along +x, the wrist on the arm's side of the path
  ik_mode: pose
  initial_joints: [0.0, -1.57, 1.57, -1.57, -1.57, 0.0]
  min_clearance_m: 0.02
  tool_radius_m: 0.01
  control_rate_hz: 500.0    # an e-Series driver's rate; null or left out: the model's (ur5: CB3, 125 Hz)
  ssm:                     # speed and separation monitoring of the whole arm (docs/safety.md)
    enabled: true
    reaction_time_s: 0.06    # T_r, s: 30 Hz sensing + transport + control period + the arm's lag
    stop_decel_mps2: 2.0     # a, m/s^2: deceleration (and acceleration) of the arm's points
    intrusion_m: 0.0         # C, m: the capsules already cover body and arm
    uncertainty_m: 0.01      # Z, m: error of the measured parts
    person_margin_mps: 0.05  # m/s added to each part's measured speed toward the arm
