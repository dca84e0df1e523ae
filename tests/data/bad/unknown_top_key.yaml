places:
  a: 1
transition:
  t: {rate: 1}
