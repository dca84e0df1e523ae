format: tasknet-scenario/1
models: [models/task_contains_itself.yaml]
base: Loop
