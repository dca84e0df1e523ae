places:
  a: 1
transitions:
  t: {rate: 1, weight: 1, in: [a]}
