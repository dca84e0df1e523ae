format: tasknet-scenario/1
models: [nothing_here.yaml]
