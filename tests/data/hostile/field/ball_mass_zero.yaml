ball_mass: 0
