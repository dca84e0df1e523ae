format: tasknet-scenario/1
initial: &p {q: 0, r: *p}
models: [models/tasks.yaml]
base: RxTask
