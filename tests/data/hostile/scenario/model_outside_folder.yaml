format: tasknet-scenario/1
models: [../../../../../../../../etc/passwd]
