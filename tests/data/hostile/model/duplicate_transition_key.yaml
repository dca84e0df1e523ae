format: tasknet-models/1
models:
  - name: M
    kind: task
    places: {a.R1Wait: 1, a.R1Go: 0}
    transitions:
      go: {in: [a.R1Wait], out: [a.R1Go]}
      go: {in: [a.R1Go], out: [a.R1Wait]}
