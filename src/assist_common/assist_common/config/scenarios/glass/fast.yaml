# §2.2.5 (2): smooth 0 -> 2 m in 2.5 s (quintic; peaks at 1.5 m/s, above the 0.5 m/s limit).
# 20 s: with the thesis tuning the loop rings after arrival (see report) and needs > 15 s to settle within 2 cm.
reference: {kind: smooth, x_final_m: 2.0, duration_s: 2.5}
time_limit_s: 30.0
