format: tasknet-scenario/1
models: [/dev/zero]
