format: tasknet-scenario/1
models: [models/two_tasks_contain_each_other.yaml]
base: A
