kick_speed: 0.1abc
