places:
  a: 1
transitions:
  t: {rate: 0, in: [a]}
