format: tasknet-scenario/1
name: pass_twice
source: "the PASS of thesis §6.2.1 (configs/thesis/pass.yaml), the receiver's message sent twice"
description: >
  The PASS of thesis §6.2.1 in its deterministic environment, except that R2 sends
  Ready2ReceiveBall twice and R1 passes on the first that arrives. The only failure is that both
  messages are lost: P(pass) = 1 − p² under independent loss p, and 1 − π·(1 − 1/L) under bursts
  of mean length L with mean loss π (the second message is lost with the chain's P(bad → bad)).
  Try: tasknet analyse configs/network/pass_twice.yaml --set comm.burst=0.3:3
assumptions:
  - The models of configs/thesis/pass.yaml; only R2's task differs (models/pass_twice_tasks.yaml).
  - Success is reaching action R2StandBy, as in the PASS.
robots: [R1, R2]
models: [../thesis/models/multi_robot.yaml, models/pass_twice_tasks.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall]
base: PASS_TWICE
initial: [BallMidField, R1MidField, R1SeeBall, R1HasBall, R1CloseToBall, R2MidField, R2SeeBall]
comm: {model: delay_loss, loss: 0.3, delay_rate: 10}
measures:
  pass_success: "#action.R2StandBy > 0"
episodes:
  end: "#action.R2StandBy > 0"
times: "0:20:0.5"
