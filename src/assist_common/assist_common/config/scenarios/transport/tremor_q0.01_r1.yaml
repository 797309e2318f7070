# §2.1.5: Kalman filter Q = 0.01 I, R = 1 I, tremor sigma = 1 cm, 10-sample dropout.
imitation: {mode: kalman}
hand: {noise_std_m: 0.01, dropout_samples: 10}
kf: {q: 0.01, r: 1.0}
