# Thesis §6.2 (multi-robot theoretical scenario): the single-robot models of §6.1 as templates for
# robots R1..Rn (Alg. 4.2.1), the actions of the PASS (Fig. 6.11) and of the coordinated soccer
# (Fig. 6.19), the observation templates (Fig. 4.9, 4.10) and the BallReset model (Fig. 6.15).
#
# Reconstructed from the text (the figures are missing):
# - Robot zones are R<k>NearOwnGoal, R<k>MidField, R<k>NearOppGoal, as in the initial state of
#   §6.2.1.1; the ball zones are shared.
# - RxHasBall / RxCloseToBall keep the consistency transitions of Fig. 6.2 (immediate); their loss
#   transitions (rates 1/5 and 1/10 in §6.1.1.2, 0.2 and 0.1 in Table 6.3) are the separate
#   models RxLoseBall / RxLoseProximity, so that the deterministic environment of Table 6.2 is the
#   same scenario without them.
# - Dribble2KickerPosture moves the kicker with the ball one zone towards its own goal area
#   (the kicker posture is near its own goal); Go2ReceiverPosture moves the receiver one zone
#   towards the opponent goal (the receiving posture); PassBall sends the ball from NearOwnGoal or
#   MidField to robot !Rx standing near the opponent goal, who then holds it (an extended template,
#   one model per ordered pair of robots: R1PassBallToR2, ...).
# - A robot holding the ball does not lose its proximity to it (RxLoseProximity tests
#   NOT_RxHasBall).
# The last two readings are calibrated against Table 6.3: with them the only failure of the PASS
# is the kicker losing the ball (rate 0.2) before the pass is over, and rows 1–7 give
# (1/1.2)² · P(message) = 0.32, 0.06, 0.62, 0.34, 0.69, 0.69 and (10/10.2)² = 0.96 — the thesis
# values to the two digits it prints.
# - CatchBall also needs that no other robot holds the ball (one ball).
# - Move2NearOwnGoal / Move2MidField / Move2NearOppGoal move the robot one zone towards the target.
# - BallReset puts a scored ball back in the midfield at rate 1 (the rate is not given; 1.0 is the
#   rate of the other §6.2.2 models).
format: tasknet-models/1
models:
  # ------------------------------------------------------------------ environment
  - name: BallPosition
    kind: environment
    places: {p.BallOwnGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOppGoal: 0}
  - name: RxPosition
    kind: environment
    places: {p.RxNearOwnGoal: 0, p.RxMidField: 0, p.RxNearOppGoal: 0, p.RxSeeBall: 0}
  - name: RxHasBall
    kind: environment
    places: {p.RxHasBall: 0, p.NOT_RxHasBall: 0, p.NOT_RxCloseToBall: 0}
    transitions:
      not_close: {weight: 1, in: [p.RxHasBall], test: [p.NOT_RxCloseToBall], out: [p.NOT_RxHasBall]}
  - name: RxCloseToBall
    kind: environment
    places:
      p.RxCloseToBall: 0
      p.NOT_RxCloseToBall: 0
      p.RxNearOwnGoal: 0
      p.RxMidField: 0
      p.RxNearOppGoal: 0
      p.BallOwnGoal: 0
      p.BallNearOwnGoal: 0
      p.BallMidField: 0
      p.BallNearOppGoal: 0
      p.BallOppGoal: 0
    transitions:
      apart_1: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOwnGoal, p.BallOwnGoal], out: [p.NOT_RxCloseToBall]}
      apart_2: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOwnGoal, p.BallMidField], out: [p.NOT_RxCloseToBall]}
      apart_3: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOwnGoal, p.BallNearOppGoal], out: [p.NOT_RxCloseToBall]}
      apart_4: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOwnGoal, p.BallOppGoal], out: [p.NOT_RxCloseToBall]}
      apart_5: {weight: 1, in: [p.RxCloseToBall], test: [p.RxMidField, p.BallOwnGoal], out: [p.NOT_RxCloseToBall]}
      apart_6: {weight: 1, in: [p.RxCloseToBall], test: [p.RxMidField, p.BallNearOwnGoal], out: [p.NOT_RxCloseToBall]}
      apart_7: {weight: 1, in: [p.RxCloseToBall], test: [p.RxMidField, p.BallNearOppGoal], out: [p.NOT_RxCloseToBall]}
      apart_8: {weight: 1, in: [p.RxCloseToBall], test: [p.RxMidField, p.BallOppGoal], out: [p.NOT_RxCloseToBall]}
      apart_9: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOppGoal, p.BallOwnGoal], out: [p.NOT_RxCloseToBall]}
      apart_10: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOppGoal, p.BallNearOwnGoal], out: [p.NOT_RxCloseToBall]}
      apart_11: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOppGoal, p.BallMidField], out: [p.NOT_RxCloseToBall]}
      apart_12: {weight: 1, in: [p.RxCloseToBall], test: [p.RxNearOppGoal, p.BallOppGoal], out: [p.NOT_RxCloseToBall]}
  - name: RxLoseBall
    kind: environment
    places: {p.RxHasBall: 0, p.NOT_RxHasBall: 0}
    transitions:
      lose: {rate: 0.2, in: [p.RxHasBall], out: [p.NOT_RxHasBall]}
  - name: RxLoseProximity
    kind: environment
    places: {p.RxCloseToBall: 0, p.NOT_RxCloseToBall: 0, p.NOT_RxHasBall: 0}
    transitions:
      lose: {rate: 0.1, in: [p.RxCloseToBall], test: [p.NOT_RxHasBall], out: [p.NOT_RxCloseToBall]}
  - name: BallReset
    kind: environment
    places: {p.BallOppGoal: 0, p.BallOwnGoal: 0, p.BallMidField: 0}
    transitions:
      reset_opp: {rate: 1, in: [p.BallOppGoal], out: [p.BallMidField]}
      reset_own: {rate: 1, in: [p.BallOwnGoal], out: [p.BallMidField]}
  # Fig. 4.9 / 4.10: robot Rx's view of robot !Rx's CloseToBall (extended templates).
  - name: RxObserves!Rx.CloseToBallDelay
    kind: environment
    places: {p.!RxCloseToBall: 0, p.NOT_!RxCloseToBall: 0, p.Rx!RxCloseToBall: 0, p.NOT_Rx!RxCloseToBall: 0}
    transitions:
      s1: {rate: 10, in: [p.NOT_Rx!RxCloseToBall], test: [p.!RxCloseToBall], out: [p.Rx!RxCloseToBall]}
      s2: {rate: 10, in: [p.Rx!RxCloseToBall], test: [p.NOT_!RxCloseToBall], out: [p.NOT_Rx!RxCloseToBall]}
  - name: RxObserves!Rx.CloseToBallErrors
    kind: environment
    places: {p.!RxCloseToBall: 0, p.NOT_!RxCloseToBall: 0, p.Rx!RxCloseToBall: 0, p.NOT_Rx!RxCloseToBall: 0}
    transitions:
      s1: {rate: 10, in: [p.NOT_Rx!RxCloseToBall], test: [p.!RxCloseToBall], out: [p.Rx!RxCloseToBall]}
      s2: {rate: 10, in: [p.Rx!RxCloseToBall], test: [p.NOT_!RxCloseToBall], out: [p.NOT_Rx!RxCloseToBall]}
      f1: {rate: 0.5, in: [p.NOT_Rx!RxCloseToBall], test: [p.NOT_!RxCloseToBall], out: [p.Rx!RxCloseToBall]}
      f2: {rate: 0.5, in: [p.Rx!RxCloseToBall], test: [p.!RxCloseToBall], out: [p.NOT_Rx!RxCloseToBall]}
  # The literal reading (§6.2.2: "an environment model per robot"): one observation model of
  # robot Rx's CloseToBall; every other robot's view (&!Rx)RxCloseToBall changes with it, at once.
  - name: RxSeen.CloseToBallDelay
    kind: environment
    places: {p.RxCloseToBall: 0, p.NOT_RxCloseToBall: 0, p.(&!Rx)RxCloseToBall: 0, p.NOT_(&!Rx)RxCloseToBall: 0}
    transitions:
      s1: {rate: 10, in: [p.NOT_(&!Rx)RxCloseToBall], test: [p.RxCloseToBall], out: [p.(&!Rx)RxCloseToBall]}
      s2: {rate: 10, in: [p.(&!Rx)RxCloseToBall], test: [p.NOT_RxCloseToBall], out: [p.NOT_(&!Rx)RxCloseToBall]}
  - name: RxSeen.CloseToBallErrors
    kind: environment
    places: {p.RxCloseToBall: 0, p.NOT_RxCloseToBall: 0, p.(&!Rx)RxCloseToBall: 0, p.NOT_(&!Rx)RxCloseToBall: 0}
    transitions:
      s1: {rate: 10, in: [p.NOT_(&!Rx)RxCloseToBall], test: [p.RxCloseToBall], out: [p.(&!Rx)RxCloseToBall]}
      s2: {rate: 10, in: [p.(&!Rx)RxCloseToBall], test: [p.NOT_RxCloseToBall], out: [p.NOT_(&!Rx)RxCloseToBall]}
      f1: {rate: 0.5, in: [p.NOT_(&!Rx)RxCloseToBall], test: [p.NOT_RxCloseToBall], out: [p.(&!Rx)RxCloseToBall]}
      f2: {rate: 0.5, in: [p.(&!Rx)RxCloseToBall], test: [p.RxCloseToBall], out: [p.NOT_(&!Rx)RxCloseToBall]}
  # ------------------------------------------------------------------ actions
  - name: RxStandBy
    kind: action
  - name: RxMove2Ball
    kind: action
    places:
      p.r.RxSeeBall: 0
      p.e.RxCloseToBall: 0
      p.NOT_RxCloseToBall: 0
      p.RxNearOwnGoal: 0
      p.RxMidField: 0
      p.RxNearOppGoal: 0
      p.BallNearOwnGoal: 0
      p.BallMidField: 0
      p.BallNearOppGoal: 0
    transitions:
      s1: {rate: 1, test: [p.r.RxSeeBall, p.BallMidField], in: [p.RxNearOwnGoal], out: [p.RxMidField]}
      s2: {rate: 1, test: [p.r.RxSeeBall, p.BallNearOppGoal], in: [p.RxNearOwnGoal], out: [p.RxMidField]}
      s3: {rate: 1, test: [p.r.RxSeeBall, p.BallNearOwnGoal], in: [p.RxMidField], out: [p.RxNearOwnGoal]}
      s4: {rate: 1, test: [p.r.RxSeeBall, p.BallNearOppGoal], in: [p.RxMidField], out: [p.RxNearOppGoal]}
      s5: {rate: 1, test: [p.r.RxSeeBall, p.BallMidField], in: [p.RxNearOppGoal], out: [p.RxMidField]}
      s6: {rate: 1, test: [p.r.RxSeeBall, p.BallNearOwnGoal], in: [p.RxNearOppGoal], out: [p.RxMidField]}
      s7: {rate: 1, test: [p.r.RxSeeBall, p.RxNearOwnGoal, p.BallNearOwnGoal], in: [p.NOT_RxCloseToBall], out: [p.e.RxCloseToBall]}
      s8: {rate: 1, test: [p.r.RxSeeBall, p.RxMidField, p.BallMidField], in: [p.NOT_RxCloseToBall], out: [p.e.RxCloseToBall]}
      s9: {rate: 1, test: [p.r.RxSeeBall, p.RxNearOppGoal, p.BallNearOppGoal], in: [p.NOT_RxCloseToBall], out: [p.e.RxCloseToBall]}
  - name: RxCatchBall
    kind: action
    places: {p.r.RxSeeBall: 0, p.r.RxCloseToBall: 0, p.NOT_RxHasBall: 0, p.e.RxHasBall: 0, p.NOT_(&!Rx)HasBall: 0}
    transitions:
      s1: {rate: 1, test: [p.r.RxSeeBall, p.r.RxCloseToBall, p.NOT_(&!Rx)HasBall], in: [p.NOT_RxHasBall], out: [p.e.RxHasBall]}
  - name: RxDribble2Goal
    kind: action
    places: {p.r.RxHasBall: 0, p.RxNearOwnGoal: 0, p.RxMidField: 0, p.e.RxNearOppGoal: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.e.BallNearOppGoal: 0}
    transitions:
      s1: {rate: 1, test: [p.r.RxHasBall], in: [p.RxNearOwnGoal, p.BallNearOwnGoal], out: [p.RxMidField, p.BallMidField]}
      s2: {rate: 1, test: [p.r.RxHasBall], in: [p.RxMidField, p.BallMidField], out: [p.e.RxNearOppGoal, p.e.BallNearOppGoal]}
  - name: RxKick2Goal
    kind: action
    places: {p.r.RxHasBall: 0, p.NOT_RxHasBall: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.e.BallOppGoal: 0}
    transitions:
      s1: {rate: 1, in: [p.r.RxHasBall, p.BallNearOppGoal], out: [p.NOT_RxHasBall, p.e.BallOppGoal]}
      s2: {rate: 0.25, in: [p.r.RxHasBall, p.BallMidField], out: [p.NOT_RxHasBall, p.e.BallOppGoal]}
      s3: {rate: 0.125, in: [p.r.RxHasBall, p.BallNearOwnGoal], out: [p.NOT_RxHasBall, p.e.BallOppGoal]}
      f1: {rate: 0.25, in: [p.r.RxHasBall, p.BallNearOppGoal], out: [p.NOT_RxHasBall, p.BallMidField]}
      f2: {rate: 0.25, in: [p.r.RxHasBall, p.BallNearOppGoal], out: [p.NOT_RxHasBall, p.BallNearOwnGoal]}
      f3: {rate: 0.25, in: [p.r.RxHasBall, p.BallMidField], out: [p.NOT_RxHasBall, p.BallNearOppGoal]}
      f4: {rate: 0.25, in: [p.r.RxHasBall, p.BallMidField], out: [p.NOT_RxHasBall, p.BallNearOwnGoal]}
      f5: {rate: 0.25, in: [p.r.RxHasBall, p.BallNearOwnGoal], out: [p.NOT_RxHasBall, p.BallMidField]}
      f6: {rate: 0.25, in: [p.r.RxHasBall, p.BallNearOwnGoal], out: [p.NOT_RxHasBall, p.BallNearOppGoal]}
  - name: RxDribble2KickerPosture
    kind: action
    places: {p.r.RxHasBall: 0, p.RxMidField: 0, p.RxNearOppGoal: 0, p.e.RxNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.e.BallNearOwnGoal: 0}
    transitions:
      s1: {rate: 1, test: [p.r.RxHasBall], in: [p.RxMidField, p.BallMidField], out: [p.e.RxNearOwnGoal, p.e.BallNearOwnGoal]}
      s2: {rate: 1, test: [p.r.RxHasBall], in: [p.RxNearOppGoal, p.BallNearOppGoal], out: [p.RxMidField, p.BallMidField]}
  - name: RxGo2ReceiverPosture
    kind: action
    places: {p.RxNearOwnGoal: 0, p.RxMidField: 0, p.e.RxNearOppGoal: 0}
    transitions:
      s1: {rate: 1, in: [p.RxNearOwnGoal], out: [p.RxMidField]}
      s2: {rate: 1, in: [p.RxMidField], out: [p.e.RxNearOppGoal]}
  - name: RxPassBallTo!Rx.
    kind: action
    description: pass from NearOwnGoal or MidField to robot !Rx waiting near the opponent goal
    places: {p.r.RxHasBall: 0, p.NOT_RxHasBall: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.e.BallNearOppGoal: 0, p.!RxNearOppGoal: 0, p.NOT_!RxHasBall: 0, p.e.!RxHasBall: 0, p.NOT_!RxCloseToBall: 0, p.!RxCloseToBall: 0}
    transitions:
      s1: {rate: 1, in: [p.r.RxHasBall, p.BallMidField, p.NOT_!RxHasBall, p.NOT_!RxCloseToBall], test: [p.!RxNearOppGoal], out: [p.NOT_RxHasBall, p.e.BallNearOppGoal, p.e.!RxHasBall, p.!RxCloseToBall]}
      s2: {rate: 1, in: [p.r.RxHasBall, p.BallNearOwnGoal, p.NOT_!RxHasBall, p.NOT_!RxCloseToBall], test: [p.!RxNearOppGoal], out: [p.NOT_RxHasBall, p.e.BallNearOppGoal, p.e.!RxHasBall, p.!RxCloseToBall]}
  - name: RxMove2NearOwnGoal
    kind: action
    places: {p.RxNearOppGoal: 0, p.RxMidField: 0, p.e.RxNearOwnGoal: 0}
    transitions:
      s1: {rate: 1, in: [p.RxMidField], out: [p.e.RxNearOwnGoal]}
      s2: {rate: 1, in: [p.RxNearOppGoal], out: [p.RxMidField]}
  - name: RxMove2MidField
    kind: action
    places: {p.RxNearOwnGoal: 0, p.RxNearOppGoal: 0, p.e.RxMidField: 0}
    transitions:
      s1: {rate: 1, in: [p.RxNearOwnGoal], out: [p.e.RxMidField]}
      s2: {rate: 1, in: [p.RxNearOppGoal], out: [p.e.RxMidField]}
  - name: RxMove2NearOppGoal
    kind: action
    places: {p.RxNearOwnGoal: 0, p.RxMidField: 0, p.e.RxNearOppGoal: 0}
    transitions:
      s1: {rate: 1, in: [p.RxNearOwnGoal], out: [p.RxMidField]}
      s2: {rate: 1, in: [p.RxMidField], out: [p.e.RxNearOppGoal]}
