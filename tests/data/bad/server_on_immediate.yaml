places:
  a: 1
transitions:
  t: {weight: 1, server: infinite, in: [a]}
