places:
  a: 1
transitions:
  t: {rate: 1, server: many, in: [a]}
