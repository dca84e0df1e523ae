# A robot name that would write its trace four folders above the run's.
format: tasknet-scenario/1
models: [models/task_contains_itself.yaml]
robots: ["../../../../elsewhere/victim", R2]
base: RxTask
