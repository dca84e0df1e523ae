# RxRole_Supporter, the literal reading (thesis §4.2: a supporter "must switch back when there is
# at least one robot close to the ball"): it goes back to an empty spot as soon as another robot
# is close to the ball, whether or not it is close itself. Perfect information (case A).
format: tasknet-models/1
models:
  - name: RxRole_Supporter
    kind: task
    places: {t.RxMove_To_Empty_Spot: 1, t.RxGet_Ball: 0, p.NOT_(&!Rx)CloseToBall: 0, p.(|!Rx)CloseToBall: 0}
    transitions:
      go: {in: [t.RxMove_To_Empty_Spot], test: [p.NOT_(&!Rx)CloseToBall], out: [t.RxGet_Ball]}
      back: {in: [t.RxGet_Ball], test: [p.(|!Rx)CloseToBall], out: [t.RxMove_To_Empty_Spot]}
