places:
  a: 1
transitions:
  t: {in: [a]}
