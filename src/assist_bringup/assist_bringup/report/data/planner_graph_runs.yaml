# Graph runs of the planner latency study: measurements, not recomputed by `assist report`
# (read by assist_bringup/report/planner_latency.py). Columns: the command, prediction on/off, runs
# succeeded, spoon-hand clearance (feeding) or ring margin (dressing) in mm, whole-arm clearance in mm, note.
source: >-
  Each row: repeated `assist run` on a 2-core machine while other work loaded it (load average 9–15; the
  quietest dressing runs, at load 4.3, were recorded with `--bag` and analysed against /human/truth).
  Stalls of 0.1–0.6 s in the planner and human_sim loops and ik_node at 160–430 Hz instead of 500 dominate
  the spread, so single runs do not compare; prediction shifts the figures the way the sim does (f3 with
  50 ms: 2 / 2 against 0 / 2). dynamic_a1.39 failed in every graph run, with or without prediction (it
  passes in the sim); in the quietest run the plan kept its margin and the arm's lag behind it at the
  start took it. Details: docs/assist_planner.md.
runs:
- command: "assist run feeding --scenario moving_hand_f2 --json"
  prediction: "on"
  succeeded: "4 / 4"
  clearance_mm: "4.8 – 17.9"
  arm_clearance_mm: "−13.2 – −8.2"
  note: >-
    the wrist meets the sweeping hand in every run (the field plans the spoon point only); in the 4.8
    mm run ik_node held 0.38 s (its clearance stop on the predicted hand, and a stale /joint_states):
    a stop, not an evasion
- command: "assist run feeding --scenario moving_hand_f2 --json --set planner.predict_obstacles=false"
  prediction: "off"
  succeeded: "3 / 4"
  clearance_mm: "−38.3 – 19.2"
  arm_clearance_mm: "−48.3 – −9.4"
  note: "the failure: ik_node at 159 Hz, human_sim stalled 0.54 s"
- command: >-
    assist run feeding --scenario moving_hand_f3 --set human.measurement.latency_s=0.05 --json
  prediction: "on"
  succeeded: "2 / 2"
  clearance_mm: "2.1, 9.0"
  arm_clearance_mm: "−7.0, −5.0"
  note: "sim (Δt = 0.01 s, 30 Hz, 50 ms): 10.6"
- command: >-
    assist run feeding --scenario moving_hand_f3 --set human.measurement.latency_s=0.05 --json --set planner.predict_obstacles=false
  prediction: "off"
  succeeded: "0 / 2"
  clearance_mm: "−7.1, −5.6"
  arm_clearance_mm: "−5.3, −3.6"
  note: "sim: −0.3"
- command: "assist run dressing --scenario dynamic_a1.39 --json"
  prediction: "on"
  succeeded: "0 / 5"
  clearance_mm: "−30.2 – −1.5"
  arm_clearance_mm: "40"
  note: >-
    in the quietest run (load 4.3, recorded): the planner's target stays within 24.6 mm of the true axis
    (sim 26.3), the tcp trails the target by up to 8 mm at t ≈ 0.4 s, where the arm moves fastest: the
    arm, not the plan, leaves the gap
- command: "assist run dressing --scenario dynamic_a1.39 --json --set planner.predict_obstacles=false"
  prediction: "off"
  succeeded: "0 / 5"
  clearance_mm: "−41.4 – −5.0"
  arm_clearance_mm: "40"
  note: "quietest run: the target itself 30.1 mm from the axis"
- command: "assist run dressing --scenario dynamic_a1.39 --set measurement.latency_s=0.05 --json"
  prediction: "on"
  succeeded: "0 / 2"
  clearance_mm: "−62.6, −2.8"
  arm_clearance_mm: "40"
  note: ""
- command: >-
    assist run dressing --scenario dynamic_a1.39 --set measurement.latency_s=0.05 --json --set planner.predict_obstacles=false
  prediction: "off"
  succeeded: "0 / 2"
  clearance_mm: "−39.3, −10.8"
  arm_clearance_mm: "40"
  note: ""
