# §1.4.5: static arm, elbow bent 90 degrees.
arm: {elbow_angle_deg: 90.0}
