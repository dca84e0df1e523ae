format: tasknet-models/1
models:
  - name: R1Go
    kind: action
    places: {a.R1Go: 1, p.R1There: 0, p.NOT_R1There: 1}
    transitions:
      s1: {rate: .inf, in: [p.NOT_R1There], test: [a.R1Go], out: [p.R1There]}
