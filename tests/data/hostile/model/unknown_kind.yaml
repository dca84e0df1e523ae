format: tasknet-models/1
models:
  - name: R1Go
    kind: behaviour
