format: tasknet-scenario/1
name: pass_partition
source: "the PASS of thesis §6.2.1 (configs/thesis/pass.yaml), with a communication-failure path"
description: >
  The PASS of thesis §6.2.1 in its deterministic environment, except that the receiver R2 reacts
  to losing R1: while it waits for the ball and its liveness monitor hears no heartbeat of R1
  (predicate R2LostR1), it stops waiting; once R1 is heard again it announces once more. A
  partition that swallows the announcement then delays the pass instead of ending it.
  Try: tasknet launch configs/network/pass_partition.yaml --mode realtime
  --partition R1-R2@0:2 --episodes 5 --out /tmp/partition
assumptions:
  - The models of configs/thesis/pass.yaml; only R2's task differs (models/pass_partition_tasks.yaml).
  - R2LostR1 belongs to R2's liveness monitor (docs/execution.md); no model of the analysis changes
    it, so the analysis predicts the team without partitions.
robots: [R1, R2]
models: [../thesis/models/multi_robot.yaml, ../thesis/models/pass_tasks.yaml, models/pass_partition_tasks.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall]
base: PASS_OVER_PARTITIONS
initial: [BallMidField, R1MidField, R1SeeBall, R1HasBall, R1CloseToBall, R2MidField, R2SeeBall]
comm: {model: delay_loss, loss: 0, delay_rate: 10}
measures:
  pass_success: "#action.R2StandBy > 0"
episodes:
  end: "#action.R2StandBy > 0"
times: "0:20:0.5"
