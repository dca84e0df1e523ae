format: tasknet-scenario/1
name: score_goal_observation
source: "Thesis §6.1.3, Fig. 6.8, 6.9; results Fig. 6.10"
description: >
  Shoot_Later with the uncontrolled ball, the robot deciding on its observation R1CloseToBall of
  CloseToBall. Five set-ups (--set observation=...): none (no observation model, the true
  predicate), delay (rate 10), larger_delay (rate 1), errors (s 1.0, f 0.1), larger_errors
  (s 1.0, f 0.5). Default: delay.
assumptions:
  - Fig. 6.9a/6.9b reconstructed — t1/s1 set R1CloseToBall while CloseToBall holds, t2/s2 clear it
    while it does not; f1/f2 do the opposite (observation errors).
  - 'The "none" set-up is the §6.1.2 setup with Shoot_Later (Get_Ball on the true CloseToBall).'
models: [models/single_robot.yaml]
environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall, ObserveCloseToBallDelay]
base: Score_Goal_Observed
initial: [BallMidField, RobotNearOwnGoal, SeeBall]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
times: "0:150:1"
variants:
  observation:
    none:
      environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall]
      base: Score_Goal
      weights: {Score_Goal.t3: 1, Score_Goal.t4: 0}
    delay: {}
    larger_delay:
      rates: {ObserveCloseToBallDelay.t1: 1, ObserveCloseToBallDelay.t2: 1}
    errors:
      environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall, ObserveCloseToBallErrors]
    larger_errors:
      environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall, ObserveCloseToBallErrors]
      rates: {ObserveCloseToBallErrors.f1: 0.5, ObserveCloseToBallErrors.f2: 0.5}
