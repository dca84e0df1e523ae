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
  # The field puts a scored ball back by itself (play=on): identification keeps BallReset as written.
  environment: [BallReset]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
times: "0:60:1"
variants:
  # §7.3.4.2: play on — a scored ball goes back to the midfield, the robot starts in the centre
  # and plays until max_time (no episode end); the measures are the places of Table 7.4.
  play:
    "off": {}
    "on":
      environment: [Ball, Robot, Possession, Nearness, BallReset]
      initial: [BallMidField, MidField, SeeBall, BallStopped, RobotStopped]
      # No end. The ball's motion (BallMovingToOppGoal, BallMovingToOwnGoal) is part of the
      # identified state: a ball kicked from the midfield lies in BallMidField as a still one does,
      # and without the motion the models that run after the kick (MoveBehindBall, CatchBall) mix
      # the rolling ball's 0.5 s to the goal area with the still ball's stay — Shoot_First, which
      # kicks from the midfield, was then predicted to regain the ball in 2 s instead of 7 s
      # (Kick2Goal 0.33 of the time against 0.09 measured, docs/thesis-results.md Table 7.4).
      episodes:
        end: ""
        predicates: [BallOwnGoal, BallNearOwnGoal, BallMidField, BallNearOppGoal, BallOppGoal, BallMovingToOwnGoal,
                     BallMovingToOppGoal, NearOwnGoal, MidField, NearOppGoal, HasBall, IsBehindBall, NearBall, SeeBall, GoalOpportunity, Aimable2Score]
      measures:
        # Table 7.4: the share of time each action runs and each predicate holds.
        action_MoveBehindBall: "#action.MoveBehindBall > 0"
        action_CatchBall: "#action.CatchBall > 0"
        action_Dribble2Goal: "#action.Dribble2Goal > 0"
        action_Aim2Score: "#action.Aim2Score > 0"
        action_Kick2Goal: "#action.Kick2Goal > 0"
        predicate_BallOwnGoal: "BallOwnGoal"
        predicate_BallNearOwnGoal: "BallNearOwnGoal"
        predicate_BallMidField: "BallMidField"
        predicate_BallNearOppGoal: "BallNearOppGoal"
        predicate_BallOppGoal: "BallOppGoal"
        predicate_NearOwnGoal: "NearOwnGoal"
        predicate_MidField: "MidField"
        predicate_NearOppGoal: "NearOppGoal"
        predicate_HasBall: "HasBall"
        predicate_IsBehindBall: "IsBehindBall"
        predicate_NearBall: "NearBall"
        predicate_SeeBall: "SeeBall"
        predicate_GoalOpportunity: "GoalOpportunity"
        predicate_Aimable2Score: "Aimable2Score"
  task:
    Shoot_First: {weights: {Score_Goal.t_aim: 1, Score_Goal.t_dribble: 0}}
    Shoot_50_50: {weights: {Score_Goal.t_aim: 1, Score_Goal.t_dribble: 1}}
    Shoot_Later: {weights: {Score_Goal.t_aim: 0, Score_Goal.t_dribble: 1}}
