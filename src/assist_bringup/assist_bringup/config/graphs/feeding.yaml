# human_sim -> (hand_tracker) -> feeding_planner -> ik_node -> ur_mock
task: feeding
controller: feeding_planner
nodes:
  - {package: human_sim, executable: human_sim, realtime_priority: 20}
  # A moving hand, measured without noise at 30 Hz (not the transport's tremor tuning, Q = 0.1,
  # R = 10, which lags it): Q = 0.01 per 0.1 s on position and velocity (the f = 4 rad/s hand
  # changes speed by up to 0.05 m/s between samples), R = 1e-4 (1 cm, a camera's noise), so
  # the gain is ~0.97 and the estimate, predicted to its publish time, follows the hand.
  - {package: assist_estimator, executable: hand_tracker, when: planner.use_tracker, realtime_priority: 30,
     params: {kf.q: 0.01, kf.r: 0.0001}}
  - {package: assist_planner, executable: feeding_planner, realtime_priority: 30}
  - {package: assist_robot, executable: ik_node, nice: -10, realtime_priority: 45}
  - {package: assist_robot, executable: ur_mock, nice: -10, realtime_priority: 50}
