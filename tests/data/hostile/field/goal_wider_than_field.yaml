width: 6
goal_width: 7
