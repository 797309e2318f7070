# §2.2.5 (1): a 1 m step of the reference.
reference: {kind: step, x_final_m: 1.0}
