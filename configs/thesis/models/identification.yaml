# Thesis §7.3 (single robot with identification): the predicates of §7.3.1 and the actions of
# Table 7.1, with hand-written models to compare against identified ones (§7.2). The thesis gives
# no hand-written models for this set-up: these are ours, with the structure of §6.1 and rates of
# the same order; identification replaces them with models estimated from runs.
# Predicates — ball zones (5), ball movement (BallMovingToOwnGoal, BallMovingToOppGoal,
# BallMovingFast, BallStopped), robot zones NearOwnGoal, MidField, NearOppGoal, RobotStopped,
# HasBall, IsBehindBall, NearBall, SeeBall, BallKicked, GoalOpportunity, Aimable2Score.
format: tasknet-models/1
models:
  - name: Ball
    kind: environment
    places: {p.BallOwnGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0,
             p.BallMovingToOwnGoal: 0, p.BallMovingToOppGoal: 0, p.BallMovingFast: 0, p.BallStopped: 0}
  - name: Robot
    kind: environment
    places: {p.NearOwnGoal: 0, p.MidField: 0, p.NearOppGoal: 0, p.RobotStopped: 0, p.SeeBall: 0}
  - name: Possession
    kind: environment
    places: {p.HasBall: 0, p.NOT_HasBall: 0, p.IsBehindBall: 0, p.NOT_IsBehindBall: 0, p.NearBall: 0, p.NOT_NearBall: 0,
             p.GoalOpportunity: 0, p.NOT_GoalOpportunity: 0, p.Aimable2Score: 0, p.NOT_Aimable2Score: 0, p.BallKicked: 0,
             p.NOT_BallKicked: 0, p.MidField: 0}
    transitions:
      lose_ball: {rate: 0.2, in: [p.HasBall], out: [p.NOT_HasBall]}
      no_ball_far: {weight: 1, in: [p.HasBall], test: [p.NOT_NearBall], out: [p.NOT_HasBall]}
      lose_behind: {rate: 0.1, in: [p.IsBehindBall], test: [p.NOT_HasBall], out: [p.NOT_IsBehindBall]}
      not_behind_far: {weight: 1, in: [p.IsBehindBall], test: [p.NOT_NearBall], out: [p.NOT_IsBehindBall]}
      lose_opportunity: {rate: 0.5, in: [p.GoalOpportunity], out: [p.NOT_GoalOpportunity]}
      opportunity_needs_ball: {weight: 1, in: [p.GoalOpportunity], test: [p.NOT_HasBall], out: [p.NOT_GoalOpportunity]}
      lose_aim: {rate: 0.2, in: [p.Aimable2Score], out: [p.NOT_Aimable2Score]}
      aimable_midfield: {rate: 0.5, in: [p.NOT_Aimable2Score], test: [p.HasBall, p.MidField], out: [p.Aimable2Score]}
      kick_over: {rate: 1, in: [p.BallKicked], out: [p.NOT_BallKicked]}
  # §7.3.4.2, Fig. 7.11 (reconstructed): a scored ball is put back in the midfield. The field does
  # it 1 s after the goal; the model's rate is 1 (the same mean).
  - name: BallReset
    kind: environment
    places: {p.BallOppGoal: 0, p.BallOwnGoal: 0, p.BallMidField: 0}
    transitions:
      reset_opp: {rate: 1, in: [p.BallOppGoal], out: [p.BallMidField]}
      reset_own: {rate: 1, in: [p.BallOwnGoal], out: [p.BallMidField]}
  - name: Nearness
    kind: environment
    places: {p.NearBall: 0, p.NOT_NearBall: 0, p.NearOwnGoal: 0, p.MidField: 0, p.NearOppGoal: 0,
             p.BallOwnGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0}
    transitions:
      apart_1: {weight: 1, in: [p.NearBall], test: [p.NearOwnGoal, p.BallMidField], out: [p.NOT_NearBall]}
      apart_2: {weight: 1, in: [p.NearBall], test: [p.NearOwnGoal, p.BallNearOppGoal], out: [p.NOT_NearBall]}
      apart_3: {weight: 1, in: [p.NearBall], test: [p.MidField, p.BallNearOwnGoal], out: [p.NOT_NearBall]}
      apart_4: {weight: 1, in: [p.NearBall], test: [p.MidField, p.BallNearOppGoal], out: [p.NOT_NearBall]}
      apart_5: {weight: 1, in: [p.NearBall], test: [p.NearOppGoal, p.BallNearOwnGoal], out: [p.NOT_NearBall]}
      apart_6: {weight: 1, in: [p.NearBall], test: [p.NearOppGoal, p.BallMidField], out: [p.NOT_NearBall]}
      in_goal_own: {weight: 1, in: [p.NearBall], test: [p.BallOwnGoal], out: [p.NOT_NearBall]}
      in_goal_opp: {weight: 1, in: [p.NearBall], test: [p.BallOppGoal], out: [p.NOT_NearBall]}
  # ------------------------------------------------------------------ Table 7.1
  - name: Stop
    kind: action
    places: {p.e.RobotStopped: 0}
    transitions:
      s1: {rate: 2, out: [p.e.RobotStopped]}
  - name: MoveBehindBall
    kind: action
    places: {p.r.SeeBall: 0, p.e.IsBehindBall: 0, p.NOT_IsBehindBall: 0, p.NearBall: 0, p.NOT_NearBall: 0,
             p.NearOwnGoal: 0, p.MidField: 0, p.NearOppGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0}
    transitions:
      s1: {rate: 0.5, test: [p.r.SeeBall, p.BallMidField], in: [p.NearOwnGoal], out: [p.MidField]}
      s2: {rate: 0.5, test: [p.r.SeeBall, p.BallNearOppGoal], in: [p.NearOwnGoal], out: [p.MidField]}
      s3: {rate: 0.5, test: [p.r.SeeBall, p.BallNearOwnGoal], in: [p.MidField], out: [p.NearOwnGoal]}
      s4: {rate: 0.5, test: [p.r.SeeBall, p.BallNearOppGoal], in: [p.MidField], out: [p.NearOppGoal]}
      s5: {rate: 0.5, test: [p.r.SeeBall, p.BallMidField], in: [p.NearOppGoal], out: [p.MidField]}
      s6: {rate: 0.5, test: [p.r.SeeBall, p.BallNearOwnGoal], in: [p.NearOppGoal], out: [p.MidField]}
      s7: {rate: 1, test: [p.r.SeeBall, p.NearOwnGoal, p.BallNearOwnGoal], in: [p.NOT_NearBall], out: [p.NearBall]}
      s8: {rate: 1, test: [p.r.SeeBall, p.MidField, p.BallMidField], in: [p.NOT_NearBall], out: [p.NearBall]}
      s9: {rate: 1, test: [p.r.SeeBall, p.NearOppGoal, p.BallNearOppGoal], in: [p.NOT_NearBall], out: [p.NearBall]}
      s10: {rate: 1, test: [p.r.SeeBall, p.NearBall], in: [p.NOT_IsBehindBall], out: [p.e.IsBehindBall]}
  - name: CatchBall
    kind: action
    places: {p.r.IsBehindBall: 0, p.r.SeeBall: 0, p.NOT_HasBall: 0, p.e.HasBall: 0}
    transitions:
      s1: {rate: 1, test: [p.r.IsBehindBall, p.r.SeeBall], in: [p.NOT_HasBall], out: [p.e.HasBall]}
  - name: Dribble2Goal
    kind: action
    places: {p.r.HasBall: 0, p.NearOwnGoal: 0, p.MidField: 0, p.e.NearOppGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0,
             p.e.BallNearOppGoal: 0, p.NOT_Aimable2Score: 0, p.e.Aimable2Score: 0}
    transitions:
      s1: {rate: 0.5, test: [p.r.HasBall], in: [p.NearOwnGoal, p.BallNearOwnGoal], out: [p.MidField, p.BallMidField]}
      s2: {rate: 0.5, test: [p.r.HasBall], in: [p.MidField, p.BallMidField], out: [p.e.NearOppGoal, p.e.BallNearOppGoal]}
      s3: {rate: 1, test: [p.r.HasBall, p.e.NearOppGoal], in: [p.NOT_Aimable2Score], out: [p.e.Aimable2Score]}
  - name: Aim2Score
    kind: action
    places: {p.r.HasBall: 0, p.r.Aimable2Score: 0, p.NOT_GoalOpportunity: 0, p.e.GoalOpportunity: 0}
    transitions:
      s1: {rate: 2, test: [p.r.HasBall, p.r.Aimable2Score], in: [p.NOT_GoalOpportunity], out: [p.e.GoalOpportunity]}
  - name: Kick2Goal
    kind: action
    places: {p.r.HasBall: 0, p.r.GoalOpportunity: 0, p.NOT_HasBall: 0, p.NOT_BallKicked: 0, p.e.BallKicked: 0,
             p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0}
    transitions:
      s1: {rate: 1.5, test: [p.r.GoalOpportunity], in: [p.r.HasBall, p.NOT_BallKicked, p.BallNearOppGoal], out: [p.NOT_HasBall, p.e.BallKicked, p.BallOppGoal]}
      s2: {rate: 0.5, test: [p.r.GoalOpportunity], in: [p.r.HasBall, p.NOT_BallKicked, p.BallMidField], out: [p.NOT_HasBall, p.e.BallKicked, p.BallOppGoal]}
      f1: {rate: 0.5, test: [p.r.GoalOpportunity], in: [p.r.HasBall, p.NOT_BallKicked, p.BallNearOppGoal], out: [p.NOT_HasBall, p.e.BallKicked, p.BallMidField]}
      f2: {rate: 0.5, test: [p.r.GoalOpportunity], in: [p.r.HasBall, p.NOT_BallKicked, p.BallMidField], out: [p.NOT_HasBall, p.e.BallKicked, p.BallNearOppGoal]}
  # ------------------------------------------------------------------ Fig. 7.7
  - name: Get_Ball
    kind: task
    places: {a.MoveBehindBall: 1, a.CatchBall: 0, p.IsBehindBall: 0, p.NOT_IsBehindBall: 0}
    transitions:
      t1: {in: [a.MoveBehindBall], test: [p.IsBehindBall], out: [a.CatchBall]}
      t2: {in: [a.CatchBall], test: [p.NOT_IsBehindBall], out: [a.MoveBehindBall]}
  - name: Score_Goal
    kind: task
    description: Score_Goal_Shoot_First / _50_50 / _Later by the weights of t_aim and t_dribble
    places: {t.Get_Ball: 1, a.Dribble2Goal: 0, a.Aim2Score: 0, a.Kick2Goal: 0, p.HasBall: 0, p.NOT_HasBall: 0,
             p.Aimable2Score: 0, p.NOT_Aimable2Score: 0, p.GoalOpportunity: 0, p.NearOppGoal: 0}
    transitions:
      t_aim: {weight: 1, in: [t.Get_Ball], test: [p.HasBall, p.Aimable2Score], out: [a.Aim2Score]}
      t_dribble: {weight: 1, in: [t.Get_Ball], test: [p.HasBall, p.Aimable2Score], out: [a.Dribble2Goal]}
      t_must_dribble: {in: [t.Get_Ball], test: [p.HasBall, p.NOT_Aimable2Score], out: [a.Dribble2Goal]}
      t_dribbled: {in: [a.Dribble2Goal], test: [p.HasBall, p.Aimable2Score, p.NearOppGoal], out: [a.Aim2Score]}
      t_aimed: {in: [a.Aim2Score], test: [p.HasBall, p.GoalOpportunity], out: [a.Kick2Goal]}
      t_lost_dribbling: {in: [a.Dribble2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball]}
      t_lost_aiming: {in: [a.Aim2Score], test: [p.NOT_HasBall], out: [t.Get_Ball]}
      t_kicked: {in: [a.Kick2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball]}
