format: tasknet-models/1
models:
  - name: Loop
    kind: task
    places: {t.Loop: 1}
