format: tasknet-scenario/1
name: identification
source: "Thesis §7.3, Table 7.1, Fig. 7.7"
description: >
  One robot, the predicates of §7.3.1 and the actions of Table 7.1 with hand-written models, and
  the three scoring tasks of §7.3.4 (--set task=Shoot_First|Shoot_50_50|Shoot_Later). Episodes
  start with the ball out of both goals and end when it enters one (§7.3.2); the data collection
  experiment selects among the actions whose running-conditions hold.
assumptions:
  - The action and environment models are hand-written (the thesis identifies them instead); they
    are the baseline that identified models are compared with.
robots: [R1]
models: [models/identification.yaml]
environment: [Ball, Robot, Possession, Nearness]
base: Score_Goal
initial: [BallMidField, NearOwnGoal, SeeBall, BallStopped, RobotStopped]
episodes:
  start: "!BallOwnGoal && !BallOppGoal"
  end: "BallOwnGoal || BallOppGoal"
  actions: [Stop, MoveBehindBall, CatchBall, Dribble2Goal, Aim2Score, Kick2Goal]
  # The identified states (§7.2): the predicates of §7.3.1 the tasks and the goals depend on.
  # RobotStopped, BallStopped and BallFast flicker with every move and would multiply the states
  # without telling the tasks anything; BallKicked is not computed by the ODE field.
  predicates: [BallOwnGoal, BallNearOwnGoal, BallMidField, BallNearOppGoal, BallOppGoal, BallMovingToOwnGoal,
               BallMovingToOppGoal, NearOwnGoal, MidField, NearOppGoal, HasBall, IsBehindBall, NearBall, SeeBall,
               GoalOpportunity, Aimable2Score]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
times: "0:60:1"
variants:
  task:
    Shoot_First: {weights: {Score_Goal.t_aim: 1, Score_Goal.t_dribble: 0}}
    Shoot_50_50: {weights: {Score_Goal.t_aim: 1, Score_Goal.t_dribble: 1}}
    Shoot_Later: {weights: {Score_Goal.t_aim: 0, Score_Goal.t_dribble: 1}}
