format: tasknet-scenario/1
name: lint-mistakes
description: The thesis PASS with a third robot and the mistakes of models/tasks.yaml.
robots: [R1, R2, R3]
models: [../../../configs/thesis/models/multi_robot.yaml, models/tasks.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall]
base: PASS
initial: [BallMidField, R1MidField, R1SeeBall, R1HasBall, R1CloseToBall, R2MidField, R2SeeBall]
comm: {model: delay_loss, success_rate: 1, failure_rate: 1}
measures:
  pass_success: "#action.R2StandBy > 0"
  both_stand_by: "#R1CoordinatedKick:a.R1StandBy > 0 && #action.R2StandBy > 0"
