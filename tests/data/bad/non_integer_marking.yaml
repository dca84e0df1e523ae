places:
  a: 1.5
