# human_sim (reference hand) -> slosh_mpc <-> glass_plant; slosh_mpc -> ik_node -> ur_mock
task: glass
controller: slosh_mpc
nodes:
  - {package: human_sim, executable: human_sim}
  - {package: assist_mpc, executable: glass_plant}
  - {package: assist_mpc, executable: slosh_mpc}
  - {package: assist_robot, executable: ik_node}
  - {package: assist_robot, executable: ur_mock}
