# The PASS tasks of configs/thesis/models/pass_tasks.yaml with two mistakes a linter should find:
# R2 says ReadyNow where R1 waits for Ready2ReceiveBall, and R3 only starts once R1 tells it Go,
# which R1 never does.
format: tasknet-models/1
models:
  - name: R1CoordinatedKick
    kind: task
    places:
      a.R1Dribble2KickerPosture: 1
      m.R1RecvR2_Ready2ReceiveBall: 1
      a.R1PassBallToR2: 0
      a.R1StandBy: 0
      p.R1GotR2_Ready2ReceiveBall: 0
      p.NOT_R1HasBall: 0
    transitions:
      pass: {in: [a.R1Dribble2KickerPosture, m.R1RecvR2_Ready2ReceiveBall], test: [p.R1GotR2_Ready2ReceiveBall], out: [a.R1PassBallToR2]}
      done: {in: [a.R1PassBallToR2], test: [p.NOT_R1HasBall], out: [a.R1StandBy]}
  - name: R2CoordinatedReceive
    kind: task
    places:
      a.R2Go2ReceiverPosture: 1
      m.R2SendR1_ReadyNow: 0
      a.R2CatchBall: 0
      a.R2StandBy: 0
      p.R2NearOppGoal: 0
      p.R2SentR1_ReadyNow: 0
      p.R2HasBall: 0
    transitions:
      ready: {in: [a.R2Go2ReceiverPosture], test: [p.R2NearOppGoal], out: [m.R2SendR1_ReadyNow]}
      catch: {in: [m.R2SendR1_ReadyNow], test: [p.R2SentR1_ReadyNow], out: [a.R2CatchBall]}
      received: {in: [a.R2CatchBall], test: [p.R2HasBall], out: [a.R2StandBy]}
  - name: R3Wait
    kind: task
    places:
      m.R3RecvR1_Go: 1
      a.R3Go2ReceiverPosture: 0
      p.R3GotR1_Go: 0
    transitions:
      go: {in: [m.R3RecvR1_Go], test: [p.R3GotR1_Go], out: [a.R3Go2ReceiverPosture]}
  - name: PASS
    kind: task
    places: {t.R1CoordinatedKick: 1, t.R2CoordinatedReceive: 1, t.R3Wait: 1}
