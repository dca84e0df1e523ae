format: tasknet-scenario/1
robots: [R1, R2]
models: [../../../../configs/thesis/models/multi_robot.yaml, ../../../../configs/thesis/models/pass_tasks.yaml]
base: PASS
rates: {RxCatchBall.s1: .nan}
