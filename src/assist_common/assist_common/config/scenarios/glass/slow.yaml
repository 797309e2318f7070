# §2.2.5 (3): smooth 0 -> 2 m in 8 s (quintic; peaks at 0.47 m/s, under the limit).
reference: {kind: smooth, x_final_m: 2.0, duration_s: 8.0}
time_limit_s: 20.0
