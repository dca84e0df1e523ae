format: tasknet-net/1
places: {a: 1, b: 0}
transitions:
  t: {rate: 1, in: [a], out: {b: 99999999999}}
