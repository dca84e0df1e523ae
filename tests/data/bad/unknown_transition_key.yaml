places:
  a: 1
transitions:
  t: {rate: 1, input: [a]}
