format: tasknet-scenario/1
name: score_goal_uncontrolled_ball
source: "Thesis §6.1.2, Fig. 6.5; results Fig. 6.6 and 6.7"
description: >
  The base setup of §6.1.1 with a ball that also moves by itself (rate 1/10 to an adjacent zone,
  goals included) whenever the robot does not hold it. Own goals become possible.
  Select the task with --set task=Shoot_First|Shoot_50_50|Shoot_Later (default Shoot_50_50).
assumptions:
  - Fig. 6.5 reconstructed as adjacent-zone moves in both directions between field zones and from
    NearOwnGoal/NearOppGoal into the goals; a ball in a goal stays there.
models: [models/single_robot.yaml]
environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall]
base: Score_Goal
initial: [BallMidField, RobotNearOwnGoal, SeeBall]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
times: "0:150:1"
variants:
  task:
    Shoot_First: {weights: {Score_Goal.t3: 0, Score_Goal.t4: 1}}
    Shoot_50_50: {weights: {Score_Goal.t3: 1, Score_Goal.t4: 1}}
    Shoot_Later: {weights: {Score_Goal.t3: 1, Score_Goal.t4: 0}}
