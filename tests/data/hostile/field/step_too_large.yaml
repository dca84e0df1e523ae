step: 0.5
