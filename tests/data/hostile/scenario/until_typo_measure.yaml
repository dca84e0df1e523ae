format: tasknet-scenario/1
robots: [R1, R2]
models: [../../../../configs/thesis/models/multi_robot.yaml, ../../../../configs/thesis/models/pass_tasks.yaml]
base: PASS
measures:
  pass_success: "#action.R2StandBi > 0"
