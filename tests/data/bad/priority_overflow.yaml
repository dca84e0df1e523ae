places:
  a: 1
transitions:
  t: {weight: 1, priority: 3000000000, in: [a]}
