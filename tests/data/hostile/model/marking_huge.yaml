format: tasknet-models/1
models:
  - name: M
    kind: task
    places: {a.R1Wait: 99999999999999999999}
