format: tasknet-scenario/1
models: [models/task_contains_itself.yaml]
robots: [/tmp/victim, R2]
base: RxTask
