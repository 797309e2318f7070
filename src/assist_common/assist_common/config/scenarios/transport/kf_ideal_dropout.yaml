# §2.1.4: Kalman filter, Q = R = 0, 10 samples without measurement.
imitation: {mode: kalman}
hand: {dropout_samples: 10}
