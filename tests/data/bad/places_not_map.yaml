places: [a, b]
