places:
  a: 1
transitions:
  t: {rate: 1, in: 3}
