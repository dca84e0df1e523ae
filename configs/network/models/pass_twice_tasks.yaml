# The PASS of configs/thesis/pass.yaml with one change, for networks that lose messages in
# bursts: the receiver R2 announces that it is ready twice, one message right after the other,
# and the kicker R1 passes on the first that arrives. Under independent loss p the pass then
# fails only when both messages are lost (p²); under bursts the second message is lost far more
# often after the first was (a lost message means the channel is in its bad state), so the
# repetition helps much less. Not a thesis model: written for TaskNet's network experiments.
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
  - name: R2CoordinatedReceiveTwice
    kind: task
    places:
      a.R2Go2ReceiverPosture: 1
      m.R2SendR1_Ready2ReceiveBall: 0
      a.R2CatchBall: 0
      a.R2StandBy: 0
      p.R2NearOppGoal: 0
      p.R2SentR1_Ready2ReceiveBall: 0
      p.R2HasBall: 0
      R2AnnouncedOnce: 0
      R2AnnouncedTwice: 0
    transitions:
      ready: {in: [a.R2Go2ReceiverPosture], test: [p.R2NearOppGoal], out: [m.R2SendR1_Ready2ReceiveBall, R2AnnouncedOnce]}
      again: {in: [m.R2SendR1_Ready2ReceiveBall, R2AnnouncedOnce], test: [p.R2SentR1_Ready2ReceiveBall], out: [m.R2SendR1_Ready2ReceiveBall, R2AnnouncedTwice]}
      catch: {in: [m.R2SendR1_Ready2ReceiveBall, R2AnnouncedTwice], test: [p.R2SentR1_Ready2ReceiveBall], out: [a.R2CatchBall]}
      received: {in: [a.R2CatchBall], test: [p.R2HasBall], out: [a.R2StandBy]}
  - name: PASS_TWICE
    kind: task
    places: {t.R1CoordinatedKick: 1, t.R2CoordinatedReceiveTwice: 1}
