ball_mass: 1e-300
