# §2.1.3: direct imitation, no noise, no dropout.
