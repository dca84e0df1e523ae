places:
  a: 1
transitions:
  t: {rate: 1, in: [a]}
  t: {rate: 2, in: [a]}
