length: 1e308
