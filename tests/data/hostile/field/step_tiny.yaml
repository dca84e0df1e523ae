# A step this small never advances the simulated time.
step: 1e-9
