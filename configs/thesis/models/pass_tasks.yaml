# Thesis §6.2.1: the tasks of the two-robot PASS (Fig. 6.12, 6.13), written without templates as
# the thesis does. R1 is the kicker, R2 the receiver. Reconstructed from the prose:
# - CoordinatedKick: Dribble2KickerPosture and Recv_Ready2ReceiveBall run in parallel; when
#   Got_Ready2ReceiveBall becomes true both stop and PassBall starts; once the ball has left, R1
#   stands by.
# - CoordinatedReceive: Go2ReceiverPosture; when near the opponent goal, Send_Ready2ReceiveBall;
#   when Sent_Ready2ReceiveBall is true, CatchBall; holding the ball, StandBy (the success state).
#   (The pass hands the ball over, see models/multi_robot.yaml.)
# - PASS runs both, each robot already committed to the pass.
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
      m.R2SendR1_Ready2ReceiveBall: 0
      a.R2CatchBall: 0
      a.R2StandBy: 0
      p.R2NearOppGoal: 0
      p.R2SentR1_Ready2ReceiveBall: 0
      p.R2HasBall: 0
    transitions:
      ready: {in: [a.R2Go2ReceiverPosture], test: [p.R2NearOppGoal], out: [m.R2SendR1_Ready2ReceiveBall]}
      catch: {in: [m.R2SendR1_Ready2ReceiveBall], test: [p.R2SentR1_Ready2ReceiveBall], out: [a.R2CatchBall]}
      received: {in: [a.R2CatchBall], test: [p.R2HasBall], out: [a.R2StandBy]}
  - name: PASS
    kind: task
    places: {t.R1CoordinatedKick: 1, t.R2CoordinatedReceive: 1}
