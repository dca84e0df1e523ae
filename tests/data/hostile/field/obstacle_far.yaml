# An obstacle far outside the field: ODE aborts on such coordinates.
obstacles: [[1, 2], [1e308, -1e308]]
