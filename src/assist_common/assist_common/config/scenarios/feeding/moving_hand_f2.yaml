# §1.3.8: right hand oscillating along z, eq. 1.23, f = 2 rad/s.
human:
  right_hand:
    center: [0.0, 0.45, 0.4]
    motion: {kind: sine_z, amplitude_m: 0.1, frequency: 2.0}
