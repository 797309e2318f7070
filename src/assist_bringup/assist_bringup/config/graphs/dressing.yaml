# human_sim -> dressing_planner -> ik_node -> ur_mock
task: dressing
controller: dressing_planner
nodes:
  - {package: human_sim, executable: human_sim, realtime_priority: 20}
  - {package: assist_planner, executable: dressing_planner, realtime_priority: 30}
  - {package: assist_robot, executable: ik_node, nice: -10, realtime_priority: 45}
  - {package: assist_robot, executable: ur_mock, nice: -10, realtime_priority: 50}
