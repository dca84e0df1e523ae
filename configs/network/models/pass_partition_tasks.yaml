# The PASS of configs/thesis/pass.yaml with a communication-failure path for the receiver, for
# networks whose links drop for seconds. R2 learns that it cannot reach R1 from its liveness
# monitor: the predicate R2LostR1 is true while no heartbeat of R1 comes over the link (R1 died,
# froze, or a partition cuts the link). Waiting for the ball, R2 then gives up waiting
# (WaitForPeer) and, once R1 is heard again, tells it once more that it is ready — the
# announcement sent into the cut was lost. R1's side is the PASS's. Not a thesis model: written
# for TaskNet's network experiments.
format: tasknet-models/1
models:
  - name: RxWaitForPeer           # nothing to do but wait: an action without transitions
    kind: action
  - name: R2CoordinatedReceiveOverPartitions
    kind: task
    places:
      a.R2Go2ReceiverPosture: 1
      m.R2SendR1_Ready2ReceiveBall: 0
      a.R2CatchBall: 0
      a.R2WaitForPeer: 0
      a.R2StandBy: 0
      p.R2NearOppGoal: 0
      p.R2SentR1_Ready2ReceiveBall: 0
      p.R2HasBall: 0
      p.R2LostR1: 0
      p.NOT_R2LostR1: 0
    transitions:
      ready: {in: [a.R2Go2ReceiverPosture], test: [p.R2NearOppGoal], out: [m.R2SendR1_Ready2ReceiveBall]}
      catch: {in: [m.R2SendR1_Ready2ReceiveBall], test: [p.R2SentR1_Ready2ReceiveBall], out: [a.R2CatchBall]}
      received: {in: [a.R2CatchBall], test: [p.R2HasBall], out: [a.R2StandBy]}
      lost: {in: [a.R2CatchBall], test: [p.R2LostR1], out: [a.R2WaitForPeer]}
      back: {in: [a.R2WaitForPeer], test: [p.NOT_R2LostR1], out: [m.R2SendR1_Ready2ReceiveBall]}
  - name: PASS_OVER_PARTITIONS
    kind: task
    places: {t.R1CoordinatedKick: 1, t.R2CoordinatedReceiveOverPartitions: 1}
