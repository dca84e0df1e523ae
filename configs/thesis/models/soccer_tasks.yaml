# Thesis §6.2.2: the three-robot coordinated soccer with implicit communication — task templates
# RxGet_Ball, RxRole_Attacker (Fig. 6.18a) and RxCoordinated_Soccer (Fig. 6.16).
# RxRole_Supporter (Fig. 4.7) is in supporter_*.yaml: the perfect-information version (case A)
# and the version deciding on observations (cases B, C); RxMove_To_Empty_Spot (Fig. 6.18b) is in
# empty_spot.yaml, or empty_zone.yaml for the literal reading of coordinated_soccer.yaml.
# Reconstructed from the prose (the figures are missing):
# - Get_Ball stops catching once another robot holds the ball (one ball for all).
# - Role_Attacker is Score_Goal of §6.1 (Shoot_50_50) for robot Rx.
# - Coordinated_Soccer makes a robot the attacker once it holds the ball and a supporter again
#   once it is no longer close to the ball.
format: tasknet-models/1
models:
  - name: RxGet_Ball
    kind: task
    places: {a.RxMove2Ball: 1, a.RxCatchBall: 0, p.RxSeeBall: 0, p.RxCloseToBall: 0, p.NOT_RxCloseToBall: 0, p.NOT_(&!Rx)HasBall: 0, p.(|!Rx)HasBall: 0}
    transitions:
      t1: {in: [a.RxMove2Ball], test: [p.RxSeeBall, p.RxCloseToBall, p.NOT_(&!Rx)HasBall], out: [a.RxCatchBall]}
      t2: {in: [a.RxCatchBall], test: [p.NOT_RxCloseToBall], out: [a.RxMove2Ball]}
      taken: {in: [a.RxCatchBall], test: [p.(|!Rx)HasBall], out: [a.RxMove2Ball]}
  - name: RxRole_Attacker
    kind: task
    places: {t.RxGet_Ball: 1, a.RxDribble2Goal: 0, a.RxKick2Goal: 0, p.RxHasBall: 0, p.NOT_RxHasBall: 0, p.RxNearOppGoal: 0}
    transitions:
      t3: {weight: 1, decision: shoot, in: [t.RxGet_Ball], test: [p.RxHasBall], out: [a.RxDribble2Goal]}
      t4: {weight: 1, decision: shoot, in: [t.RxGet_Ball], test: [p.RxHasBall], out: [a.RxKick2Goal]}
      t5: {in: [a.RxDribble2Goal], test: [p.NOT_RxHasBall], out: [t.RxGet_Ball]}
      t6: {in: [a.RxDribble2Goal], test: [p.RxHasBall, p.RxNearOppGoal], out: [a.RxKick2Goal]}
      t7: {in: [a.RxKick2Goal], test: [p.NOT_RxHasBall], out: [t.RxGet_Ball]}
  - name: RxCoordinated_Soccer
    kind: task
    places: {t.RxRole_Supporter: 1, t.RxRole_Attacker: 0, p.RxHasBall: 0, p.NOT_RxCloseToBall: 0}
    transitions:
      attack: {in: [t.RxRole_Supporter], test: [p.RxHasBall], out: [t.RxRole_Attacker]}
      support: {in: [t.RxRole_Attacker], test: [p.NOT_RxCloseToBall], out: [t.RxRole_Supporter]}
