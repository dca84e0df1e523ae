# R1 tells R2 and R3 to start and waits for both acknowledgements; each of them acknowledges as
# soon as it is told. Every message can be lost; a lost one is not sent again, so the plan then
# waits for ever (the episode ends at max_time). Not a thesis model: the example of a measure
# over communication predicates (docs/scenario-format.md).
format: tasknet-models/1
models:
  - name: R1Coordinate
    kind: task
    places:
      m.R1SendR2_Go: 1
      m.R1SendR3_Go: 1
      m.R1RecvR2_Ack: 1
      m.R1RecvR3_Ack: 1
      a.R1StandBy: 0
      p.R1GotR2_Ack: 0
      p.R1GotR3_Ack: 0
    transitions:
      both: {in: [m.R1RecvR2_Ack, m.R1RecvR3_Ack], test: [p.R1GotR2_Ack, p.R1GotR3_Ack], out: [a.R1StandBy]}
  - name: R2Acknowledge
    kind: task
    places:
      m.R2RecvR1_Go: 1
      m.R2SendR1_Ack: 0
      a.R2StandBy: 0
      p.R2GotR1_Go: 0
      p.R2SentR1_Ack: 0
    transitions:
      told: {in: [m.R2RecvR1_Go], test: [p.R2GotR1_Go], out: [m.R2SendR1_Ack]}
      acknowledged: {in: [m.R2SendR1_Ack], test: [p.R2SentR1_Ack], out: [a.R2StandBy]}
  - name: R3Acknowledge
    kind: task
    places:
      m.R3RecvR1_Go: 1
      m.R3SendR1_Ack: 0
      a.R3StandBy: 0
      p.R3GotR1_Go: 0
      p.R3SentR1_Ack: 0
    transitions:
      told: {in: [m.R3RecvR1_Go], test: [p.R3GotR1_Go], out: [m.R3SendR1_Ack]}
      acknowledged: {in: [m.R3SendR1_Ack], test: [p.R3SentR1_Ack], out: [a.R3StandBy]}
  - name: Team
    kind: task
    places: {t.R1Coordinate: 1, t.R2Acknowledge: 1, t.R3Acknowledge: 1}
  - name: R1StandBy
    kind: action
  - name: R2StandBy
    kind: action
  - name: R3StandBy
    kind: action
