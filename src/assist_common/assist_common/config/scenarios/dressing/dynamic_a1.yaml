# §1.4.6: alpha = 45 deg, shoulder oscillation xi = 15 deg sin(a t), a = 1 rad/s; X0 = A.
arm: {elbow_angle_deg: 45.0, shoulder_rate: 1.0}
ring: {start_offset: [0.0, 0.0, 0.0]}
