format: tasknet-scenario/1
name: score_goal_properties
source: "Thesis §6.1.2 (the uncontrolled ball of configs/thesis/score_goal_uncontrolled_ball.yaml)"
description: >
  One robot scoring with a ball that also moves by itself; the worked example of
  docs/properties.md. Labels name conditions for properties, reward structures price time spent
  in states and transitions fired, and the queries below are those of score_goal.props written
  inline (tasknet analyse evaluates both).
models: [../thesis/models/single_robot.yaml]
environment: [BallPosition, BallPositionUncontrolled, RobotPosition, SeeBall, HasBall, CloseToBall]
base: Score_Goal
initial: [BallMidField, RobotNearOwnGoal, SeeBall]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
labels:
  scored: "BallOppGoal || BallOwnGoal"       # the episode is over, either way
  holding: HasBall
rewards:
  # seconds spent dribbling, at 2 units a second, plus 1 a second chasing the ball
  effort: {state: "E[2 * #action.Dribble2Goal + #action.Move2Ball]"}
  # each decision to kick (t4) and to dribble (t3) of the random switch
  decisions: {transitions: {Score_Goal.t4: 1, Score_Goal.t3: 1}}
  # both: time dribbling, and a cost of 5 per kick
  cost: {state: "#action.Dribble2Goal > 0", transitions: {Score_Goal.t4: 5}}
queries:
  - 'P=? [F<=30 "goal"]'                  # a measure's name stands for its condition
  - 'P>=0.5 [!"scored" U<=60 "goal"]'
  - 'R{"cost"}=? [F "scored"]'             # the cost of an episode
times: "0:150:1"
