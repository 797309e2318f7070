# human_sim (measured hand) -> hand_tracker -> imitation_controller -> ik_node -> ur_mock
task: transport
controller: imitation_controller
nodes:
  - {package: human_sim, executable: human_sim}
  - {package: assist_estimator, executable: hand_tracker}
  - {package: assist_estimator, executable: imitation_controller}
  - {package: assist_robot, executable: ik_node}
  - {package: assist_robot, executable: ur_mock}
