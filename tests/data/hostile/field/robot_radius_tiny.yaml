robot_radius: 1e-9
