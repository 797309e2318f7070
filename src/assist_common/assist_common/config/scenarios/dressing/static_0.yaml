# §1.4.5: static arm, elbow bent 0 degrees.
arm: {elbow_angle_deg: 0.0}
