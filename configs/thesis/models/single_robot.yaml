# Thesis §6.1 (single-robot theoretical scenario): environment models (Fig. 6.2), action models
# (Table 6.1, Fig. 6.3), task plans Get_Ball (Fig. 3.9) and Score_Goal (Fig. 3.10), the
# uncontrolled ball position model (Fig. 6.5) and the observation models (Fig. 6.9).
#
# The figures are missing from the thesis text; these models are reconstructed from the prose:
# - Fig. 6.2: robot and ball positions never change by themselves. HasBall is lost at rate 1/5 and
#   CloseToBall at rate 1/10 (§6.1.1.2). The transitions that "maintain the logic properties"
#   (no CloseToBall when robot and ball are in different areas; no HasBall without CloseToBall)
#   are taken to be immediate: they restore consistency in zero time.
# - Fig. 6.3: Move2Ball moves the robot one zone towards the ball (never into a goal: robots have
#   no goal zones) and, once in the ball's area, makes CloseToBall true. Dribble2Goal moves robot
#   and ball together one zone towards the opponent goal. Kick2Goal scores from NearOppGoal (s1,
#   rate 1), MidField (s2, 1/4) and NearOwnGoal (s3, 1/8); each failure (rate 1/4) sends the ball
#   to one of the other two field zones ("the ball can end in any place of the field", never the
#   own goal). Every kick loses the ball. All other success transitions have rate 1.0 (§6.1.1.3;
#   the "5 seconds" example in §6.1.1.2 contradicts this and is not followed).
# - Fig. 3.10: from Get_Ball with HasBall, t3 starts Dribble2Goal and t4 Kick2Goal (the random
#   switch); Dribble2Goal hands over to Kick2Goal when near the opponent goal; losing the ball in
#   either returns to Get_Ball.
# - Fig. 6.5: without ball possession the ball moves to an adjacent zone at rate 1/10, including
#   into either goal; a ball in a goal stays there.
# - Fig. 6.9: R1CloseToBall follows CloseToBall with delay (t1, t2) or with delays and errors
#   (s1, s2 follow; f1, f2 contradict).
format: tasknet-models/1
models:
  # ------------------------------------------------------------------ environment (Fig. 6.2)
  - name: BallPosition
    kind: environment
    places: {p.BallOwnGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0}
  - name: RobotPosition
    kind: environment
    places: {p.RobotNearOwnGoal: 0, p.RobotMidField: 0, p.RobotNearOppGoal: 0}
  - name: SeeBall
    kind: environment
    places: {p.SeeBall: 0}
  - name: HasBall
    kind: environment
    places: {p.HasBall: 0, p.NOT_HasBall: 0, p.NOT_CloseToBall: 0}
    transitions:
      lose: {rate: 0.2, in: [p.HasBall], out: [p.NOT_HasBall]}
      not_close: {weight: 1, in: [p.HasBall], test: [p.NOT_CloseToBall], out: [p.NOT_HasBall]}
  - name: CloseToBall
    kind: environment
    places:
      p.CloseToBall: 0
      p.NOT_CloseToBall: 0
      p.RobotNearOwnGoal: 0
      p.RobotMidField: 0
      p.RobotNearOppGoal: 0
      p.BallOwnGoal: 0
      p.BallNearOwnGoal: 0
      p.BallMidField: 0
      p.BallNearOppGoal: 0
      p.BallOppGoal: 0
    transitions:
      lose: {rate: 0.1, in: [p.CloseToBall], out: [p.NOT_CloseToBall]}
      apart_1: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOwnGoal, p.BallOwnGoal], out: [p.NOT_CloseToBall]}
      apart_2: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOwnGoal, p.BallMidField], out: [p.NOT_CloseToBall]}
      apart_3: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOwnGoal, p.BallNearOppGoal], out: [p.NOT_CloseToBall]}
      apart_4: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOwnGoal, p.BallOppGoal], out: [p.NOT_CloseToBall]}
      apart_5: {weight: 1, in: [p.CloseToBall], test: [p.RobotMidField, p.BallOwnGoal], out: [p.NOT_CloseToBall]}
      apart_6: {weight: 1, in: [p.CloseToBall], test: [p.RobotMidField, p.BallNearOwnGoal], out: [p.NOT_CloseToBall]}
      apart_7: {weight: 1, in: [p.CloseToBall], test: [p.RobotMidField, p.BallNearOppGoal], out: [p.NOT_CloseToBall]}
      apart_8: {weight: 1, in: [p.CloseToBall], test: [p.RobotMidField, p.BallOppGoal], out: [p.NOT_CloseToBall]}
      apart_9: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOppGoal, p.BallOwnGoal], out: [p.NOT_CloseToBall]}
      apart_10: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOppGoal, p.BallNearOwnGoal], out: [p.NOT_CloseToBall]}
      apart_11: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOppGoal, p.BallMidField], out: [p.NOT_CloseToBall]}
      apart_12: {weight: 1, in: [p.CloseToBall], test: [p.RobotNearOppGoal, p.BallOppGoal], out: [p.NOT_CloseToBall]}
  # ------------------------------------------------------------------ §6.1.2 (Fig. 6.5)
  - name: BallPositionUncontrolled
    kind: environment
    places: {p.BallOwnGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0, p.NOT_HasBall: 0}
    transitions:
      to_own_goal: {rate: 0.1, in: [p.BallNearOwnGoal], test: [p.NOT_HasBall], out: [p.BallOwnGoal]}
      own_to_mid: {rate: 0.1, in: [p.BallNearOwnGoal], test: [p.NOT_HasBall], out: [p.BallMidField]}
      mid_to_own: {rate: 0.1, in: [p.BallMidField], test: [p.NOT_HasBall], out: [p.BallNearOwnGoal]}
      mid_to_opp: {rate: 0.1, in: [p.BallMidField], test: [p.NOT_HasBall], out: [p.BallNearOppGoal]}
      opp_to_mid: {rate: 0.1, in: [p.BallNearOppGoal], test: [p.NOT_HasBall], out: [p.BallMidField]}
      to_opp_goal: {rate: 0.1, in: [p.BallNearOppGoal], test: [p.NOT_HasBall], out: [p.BallOppGoal]}
  # ------------------------------------------------------------------ §6.1.3 (Fig. 6.9)
  - name: ObserveCloseToBallDelay
    kind: environment
    places: {p.CloseToBall: 0, p.NOT_CloseToBall: 0, p.R1CloseToBall: 0, p.NOT_R1CloseToBall: 0}
    transitions:
      t1: {rate: 10, in: [p.NOT_R1CloseToBall], test: [p.CloseToBall], out: [p.R1CloseToBall]}
      t2: {rate: 10, in: [p.R1CloseToBall], test: [p.NOT_CloseToBall], out: [p.NOT_R1CloseToBall]}
  - name: ObserveCloseToBallErrors
    kind: environment
    places: {p.CloseToBall: 0, p.NOT_CloseToBall: 0, p.R1CloseToBall: 0, p.NOT_R1CloseToBall: 0}
    transitions:
      s1: {rate: 1.0, in: [p.NOT_R1CloseToBall], test: [p.CloseToBall], out: [p.R1CloseToBall]}
      s2: {rate: 1.0, in: [p.R1CloseToBall], test: [p.NOT_CloseToBall], out: [p.NOT_R1CloseToBall]}
      f1: {rate: 0.1, in: [p.NOT_R1CloseToBall], test: [p.NOT_CloseToBall], out: [p.R1CloseToBall]}
      f2: {rate: 0.1, in: [p.R1CloseToBall], test: [p.CloseToBall], out: [p.NOT_R1CloseToBall]}
  # ------------------------------------------------------------------ actions (Table 6.1, Fig. 6.3)
  - name: StandBy
    kind: action
  - name: Move2Ball
    kind: action
    places:
      p.r.SeeBall: 0
      p.e.CloseToBall: 0
      p.NOT_CloseToBall: 0
      p.RobotNearOwnGoal: 0
      p.RobotMidField: 0
      p.RobotNearOppGoal: 0
      p.BallNearOwnGoal: 0
      p.BallMidField: 0
      p.BallNearOppGoal: 0
    transitions:
      s1: {rate: 1, test: [p.r.SeeBall, p.BallMidField], in: [p.RobotNearOwnGoal], out: [p.RobotMidField]}
      s2: {rate: 1, test: [p.r.SeeBall, p.BallNearOppGoal], in: [p.RobotNearOwnGoal], out: [p.RobotMidField]}
      s3: {rate: 1, test: [p.r.SeeBall, p.BallNearOwnGoal], in: [p.RobotMidField], out: [p.RobotNearOwnGoal]}
      s4: {rate: 1, test: [p.r.SeeBall, p.BallNearOppGoal], in: [p.RobotMidField], out: [p.RobotNearOppGoal]}
      s5: {rate: 1, test: [p.r.SeeBall, p.BallMidField], in: [p.RobotNearOppGoal], out: [p.RobotMidField]}
      s6: {rate: 1, test: [p.r.SeeBall, p.BallNearOwnGoal], in: [p.RobotNearOppGoal], out: [p.RobotMidField]}
      s7: {rate: 1, test: [p.r.SeeBall, p.RobotNearOwnGoal, p.BallNearOwnGoal], in: [p.NOT_CloseToBall], out: [p.e.CloseToBall]}
      s8: {rate: 1, test: [p.r.SeeBall, p.RobotMidField, p.BallMidField], in: [p.NOT_CloseToBall], out: [p.e.CloseToBall]}
      s9: {rate: 1, test: [p.r.SeeBall, p.RobotNearOppGoal, p.BallNearOppGoal], in: [p.NOT_CloseToBall], out: [p.e.CloseToBall]}
  - name: CatchBall
    kind: action
    places: {p.r.SeeBall: 0, p.r.CloseToBall: 0, p.NOT_HasBall: 0, p.e.HasBall: 0}
    transitions:
      s1: {rate: 1, test: [p.r.SeeBall, p.r.CloseToBall], in: [p.NOT_HasBall], out: [p.e.HasBall]}
  - name: Dribble2Goal
    kind: action
    places: {p.r.HasBall: 0, p.RobotNearOwnGoal: 0, p.RobotMidField: 0, p.e.RobotNearOppGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.e.BallNearOppGoal: 0}
    transitions:
      s1: {rate: 1, test: [p.r.HasBall], in: [p.RobotNearOwnGoal, p.BallNearOwnGoal], out: [p.RobotMidField, p.BallMidField]}
      s2: {rate: 1, test: [p.r.HasBall], in: [p.RobotMidField, p.BallMidField], out: [p.e.RobotNearOppGoal, p.e.BallNearOppGoal]}
  - name: Kick2Goal
    kind: action
    places: {p.r.HasBall: 0, p.NOT_HasBall: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.e.BallOppGoal: 0}
    transitions:
      s1: {rate: 1, in: [p.r.HasBall, p.BallNearOppGoal], out: [p.NOT_HasBall, p.e.BallOppGoal]}
      s2: {rate: 0.25, in: [p.r.HasBall, p.BallMidField], out: [p.NOT_HasBall, p.e.BallOppGoal]}
      s3: {rate: 0.125, in: [p.r.HasBall, p.BallNearOwnGoal], out: [p.NOT_HasBall, p.e.BallOppGoal]}
      f1: {rate: 0.25, in: [p.r.HasBall, p.BallNearOppGoal], out: [p.NOT_HasBall, p.BallMidField]}
      f2: {rate: 0.25, in: [p.r.HasBall, p.BallNearOppGoal], out: [p.NOT_HasBall, p.BallNearOwnGoal]}
      f3: {rate: 0.25, in: [p.r.HasBall, p.BallMidField], out: [p.NOT_HasBall, p.BallNearOppGoal]}
      f4: {rate: 0.25, in: [p.r.HasBall, p.BallMidField], out: [p.NOT_HasBall, p.BallNearOwnGoal]}
      f5: {rate: 0.25, in: [p.r.HasBall, p.BallNearOwnGoal], out: [p.NOT_HasBall, p.BallMidField]}
      f6: {rate: 0.25, in: [p.r.HasBall, p.BallNearOwnGoal], out: [p.NOT_HasBall, p.BallNearOppGoal]}
  # ------------------------------------------------------------------ tasks (Fig. 3.9, 3.10, 6.8)
  - name: Get_Ball
    kind: task
    places: {a.Move2Ball: 1, a.CatchBall: 0, p.SeeBall: 0, p.CloseToBall: 0, p.NOT_CloseToBall: 0}
    transitions:
      t1: {in: [a.Move2Ball], test: [p.SeeBall, p.CloseToBall], out: [a.CatchBall]}
      t2: {in: [a.CatchBall], test: [p.NOT_CloseToBall], out: [a.Move2Ball]}
  - name: Get_Ball_Observed
    kind: task
    description: Get_Ball deciding on the robot's observation R1CloseToBall (Fig. 6.8)
    places: {a.Move2Ball: 1, a.CatchBall: 0, p.SeeBall: 0, p.R1CloseToBall: 0, p.NOT_R1CloseToBall: 0}
    transitions:
      t1: {in: [a.Move2Ball], test: [p.SeeBall, p.R1CloseToBall], out: [a.CatchBall]}
      t2: {in: [a.CatchBall], test: [p.NOT_R1CloseToBall], out: [a.Move2Ball]}
  - name: Score_Goal
    kind: task
    places: {t.Get_Ball: 1, a.Dribble2Goal: 0, a.Kick2Goal: 0, p.HasBall: 0, p.NOT_HasBall: 0, p.RobotNearOppGoal: 0}
    transitions:
      t3: {weight: 1, decision: shoot, in: [t.Get_Ball], test: [p.HasBall], out: [a.Dribble2Goal]}
      t4: {weight: 1, decision: shoot, in: [t.Get_Ball], test: [p.HasBall], out: [a.Kick2Goal]}
      t5: {in: [a.Dribble2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball]}
      t6: {in: [a.Dribble2Goal], test: [p.HasBall, p.RobotNearOppGoal], out: [a.Kick2Goal]}
      t7: {in: [a.Kick2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball]}
  - name: Score_Goal_Observed
    kind: task
    description: Score_Goal with Get_Ball_Observed (§6.1.3)
    places: {t.Get_Ball_Observed: 1, a.Dribble2Goal: 0, a.Kick2Goal: 0, p.HasBall: 0, p.NOT_HasBall: 0, p.RobotNearOppGoal: 0}
    transitions:
      t3: {weight: 1, in: [t.Get_Ball_Observed], test: [p.HasBall], out: [a.Dribble2Goal]}
      t4: {weight: 0, in: [t.Get_Ball_Observed], test: [p.HasBall], out: [a.Kick2Goal]}
      t5: {in: [a.Dribble2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball_Observed]}
      t6: {in: [a.Dribble2Goal], test: [p.HasBall, p.RobotNearOppGoal], out: [a.Kick2Goal]}
      t7: {in: [a.Kick2Goal], test: [p.NOT_HasBall], out: [t.Get_Ball_Observed]}
