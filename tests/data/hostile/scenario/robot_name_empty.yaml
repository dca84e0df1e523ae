format: tasknet-scenario/1
models: [models/task_contains_itself.yaml]
robots: ["", R2]
base: RxTask
