# §1.3.7: both hands near AB, on opposite sides.
human:
  right_hand: {center: [0.05, 0.5, 0.34]}
  left_hand: {center: [-0.05, 0.35, 0.55]}
