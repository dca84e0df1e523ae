places:
  a: -1
