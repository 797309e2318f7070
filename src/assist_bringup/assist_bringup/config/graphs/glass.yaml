# human_sim (reference hand) -> slosh_mpc <-> glass_plant; slosh_mpc -> ik_node -> ur_mock
task: glass
controller: slosh_mpc
nodes:
  - {package: human_sim, executable: human_sim, realtime_priority: 20}
  # The 100 Hz MPC loop has a deadline: run it and its plant at a higher priority.
  - {package: assist_mpc, executable: glass_plant, nice: -10, realtime_priority: 50}
  - {package: assist_mpc, executable: slosh_mpc, nice: -10, realtime_priority: 40}
  - {package: assist_robot, executable: ik_node, nice: -10, realtime_priority: 45}
  - {package: assist_robot, executable: ur_mock, nice: -10, realtime_priority: 50}
