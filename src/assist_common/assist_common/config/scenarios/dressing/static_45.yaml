# §1.4.5: static arm, elbow bent 45 degrees.
arm: {elbow_angle_deg: 45.0}
