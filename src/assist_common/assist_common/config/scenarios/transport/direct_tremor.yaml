# §2.1.5: direct imitation of a hand with tremor (sigma = 1 cm), with the 10-sample dropout.
hand: {noise_std_m: 0.01, dropout_samples: 10}
