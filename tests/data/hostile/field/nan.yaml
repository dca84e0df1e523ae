robot_speed: .nan
