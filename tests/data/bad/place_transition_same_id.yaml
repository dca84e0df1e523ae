places:
  x: 1
transitions:
  x: {rate: 1, in: [x]}
