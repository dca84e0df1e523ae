format: tasknet-scenario/1
name: pass_probabilistic
source: "Thesis §6.2.1, Table 6.3 (probabilistic environment)"
description: >
  The PASS of pass.yaml with the full HasBall and CloseToBall environment models of each robot:
  the kicker can lose the ball (rate 0.2) and either robot its proximity to the ball (rate 0.1);
  the ball position stays deterministic. Table 6.3's rows: --set row=1..7.
assumptions:
  - As pass.yaml. The loss transitions are RxLoseBall (0.2) and RxLoseProximity (0.1).
  - Losing the ball ends the pass as a failure; no recovery is planned in the thesis's tasks.
robots: [R1, R2]
models: [models/multi_robot.yaml, models/pass_tasks.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, RxLoseBall, RxLoseProximity]
base: PASS
initial: [BallMidField, R1MidField, R1SeeBall, R1HasBall, R1CloseToBall, R2MidField, R2SeeBall]
comm: {model: delay_loss, success_rate: 1, failure_rate: 1}
measures:
  pass_success: "#action.R2StandBy > 0"
times: "0:20:0.5"
variants:
  row:
    "1": {comm: {success_rate: 1, failure_rate: 1}}
    "2": {comm: {success_rate: 1, failure_rate: 10}}
    "3": {comm: {success_rate: 10, failure_rate: 1}}
    "4": {comm: {success_rate: 10, failure_rate: 10}}
    "5": {comm: {success_rate: 100, failure_rate: 0.1}}
    "6": {comm: {success_rate: 10000, failure_rate: 0.0001}}
    "7":
      comm: {success_rate: 10000, failure_rate: 0.0001}
      rates:
        RxDribble2KickerPosture.s1: 10
        RxDribble2KickerPosture.s2: 10
        RxPassBallTo!Rx..s1: 10
        RxPassBallTo!Rx..s2: 10
        RxGo2ReceiverPosture.s1: 10
        RxGo2ReceiverPosture.s2: 10
        RxCatchBall.s1: 10
