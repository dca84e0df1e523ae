places:
  a: 1
transitions:
  t: {rate: 1, priority: 2, in: [a]}
