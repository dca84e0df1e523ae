format: tasknet-scenario/1
robots: -3
models: [../../../../configs/thesis/models/multi_robot.yaml, ../../../../configs/thesis/models/pass_tasks.yaml]
