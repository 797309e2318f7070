# human_sim -> (hand_tracker) -> feeding_planner -> ik_node -> ur_mock
task: feeding
controller: feeding_planner
nodes:
  - {package: human_sim, executable: human_sim}
  - {package: assist_estimator, executable: hand_tracker, when: planner.use_tracker}
  - {package: assist_planner, executable: feeding_planner}
  - {package: assist_robot, executable: ik_node}
  - {package: assist_robot, executable: ur_mock}
