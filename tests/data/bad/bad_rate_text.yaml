places:
  a: 1
transitions:
  t: {rate: fast, in: [a]}
