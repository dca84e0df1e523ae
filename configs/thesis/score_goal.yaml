format: tasknet-scenario/1
name: score_goal
source: "Thesis §6.1.1 (base setup), Fig. 3.9, 3.10, 6.2, 6.3; results Fig. 6.4"
description: >
  One robot scores in the opponent goal. The robot starts near its own goal and the ball in the
  midfield; the robot always sees the ball; nothing moves the ball but the robot's actions.
  Select the task with --set task=Shoot_First|Shoot_50_50|Shoot_Later (default Shoot_50_50).
assumptions:
  - Models reconstructed from the text of §6.1.1 (see models/single_robot.yaml for each choice).
  - Shoot_First sets the weights of Score_Goal (t3, t4) to (0, 1), Shoot_50_50 to (1, 1) and
    Shoot_Later to (1, 0), as §6.1.1.4 states.
models: [models/single_robot.yaml]
environment: [BallPosition, RobotPosition, SeeBall, HasBall, CloseToBall]
base: Score_Goal
initial: [BallMidField, RobotNearOwnGoal, SeeBall]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
times: "0:100:1"
variants:
  task:
    Shoot_First: {weights: {Score_Goal.t3: 0, Score_Goal.t4: 1}}
    Shoot_50_50: {weights: {Score_Goal.t3: 1, Score_Goal.t4: 1}}
    Shoot_Later: {weights: {Score_Goal.t3: 1, Score_Goal.t4: 0}}
