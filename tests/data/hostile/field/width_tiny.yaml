width: 1e-9
