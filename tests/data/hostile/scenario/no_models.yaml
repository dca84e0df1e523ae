format: tasknet-scenario/1
name: x
