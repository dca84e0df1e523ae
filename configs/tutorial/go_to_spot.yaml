format: tasknet-scenario/1
name: go_to_spot
description: >
  R1 tells R2 to go to a spot; R2 goes there and confirms. Either message can be lost. The
  tutorial's plan (docs/tutorial.md).
robots: [R1, R2]
models: [models/actions.yaml, models/tasks.yaml]
base: Mission
comm: {model: delay_loss, loss: 0.1, delay_rate: 10}
measures:
  confirmed: "#action.R1StandBy > 0"
  r2_at_spot: "R2AtSpot"
episodes:
  end: "#action.R1StandBy > 0"
times: "0:10:1"
