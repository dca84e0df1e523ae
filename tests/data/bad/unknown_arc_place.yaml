places:
  queue: 1
transitions:
  serve:
    rate: 1
    in: [qeue]
