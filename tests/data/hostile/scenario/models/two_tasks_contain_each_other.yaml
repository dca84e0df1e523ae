format: tasknet-models/1
models:
  - name: A
    kind: task
    places: {t.B: 1}
  - name: B
    kind: task
    places: {t.A: 1}
