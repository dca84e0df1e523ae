format: tasknet-net/7
places:
  a: 1
