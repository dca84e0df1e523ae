places:
  a: 1
transitions:
  t:
    rate: -2
    in: [a]
