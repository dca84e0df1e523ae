format: tasknet-scenario/1
name: late_listener
description: >
  R2 says Hello at once; R1 listens only once it is ready (after Exp(1) s). With the thesis's
  rendezvous (comm.semantics: rendezvous) R2 keeps the message in its Send until R1 has it or it
  is lost: delivered only while both run, lost at λf meanwhile, so P(heard) = a/(a + λf) ·
  λs/(λs + λf) = 1/1.8 · 0.8 = 0.444 (a = 1, λs = 3.2, λf = 0.8). With hand_over the robots hand
  the message to the network at once, and one arriving before R1 listens is discarded.
robots: [R1, R2]
models: [models/late_listener.yaml]
base: Team
initial: []
comm: {model: delay_loss, loss: 0.2, delay_rate: 4, semantics: rendezvous}
measures:
  heard: "#action.R1StandBy > 0"
  r2_done: "#action.R2StandBy > 0"
episodes:
  end: "#action.R1StandBy > 0"
times: "0:5:1"
