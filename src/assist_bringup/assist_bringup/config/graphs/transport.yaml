# human_sim (measured hand) -> hand_tracker -> imitation_controller -> ik_node -> ur_mock
task: transport
controller: imitation_controller
nodes:
  - {package: human_sim, executable: human_sim, realtime_priority: 20}
  - {package: assist_estimator, executable: hand_tracker, realtime_priority: 30}
  - {package: assist_estimator, executable: imitation_controller, realtime_priority: 30}
  # The person's hand is the box's other end, measured with a scripted 1 s dropout that the
  # Kalman tracker bridges; the arm's clearance watch keeps the last measured hand for up to
  # 1.5 s (at 0.1 m/s it is then at most 15 cm stale, the box is 20 cm long) instead of
  # stopping the co-carried box in every dropout.
  - {package: assist_robot, executable: ik_node, nice: -10, realtime_priority: 45,
     params: {person_timeout_s: 1.5}}
  - {package: assist_robot, executable: ur_mock, nice: -10, realtime_priority: 50}
