format: tasknet-scenario/1
name: acknowledge
description: >
  R1 tells R2 and R3 to start and waits for both to acknowledge; each message is lost with
  probability 0.2 and none is sent again, so both acknowledgements arrive with probability
  (0.8 · 0.8)² = 0.4096. The measure both_acked reads R1's communication predicates, which only
  R1 knows: the world scores it from what R1 tells it (docs/execution.md).
robots: [R1, R2, R3]
models: [models/acknowledge.yaml]
base: Team
comm: {model: delay_loss, loss: 0.2, delay_rate: 10}
measures:
  both_acked: "R1GotR2_Ack && R1GotR3_Ack"
  done: "#action.R1StandBy > 0"
times: "0:5:0.5"
