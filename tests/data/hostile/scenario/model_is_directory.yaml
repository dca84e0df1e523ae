format: tasknet-scenario/1
models: [.]
