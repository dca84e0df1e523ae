# RxRole_Supporter, the literal reading (thesis §4.2: a supporter "must switch back when there is
# at least one robot close to the ball"), deciding on observations (cases B, C): it goes back as
# soon as it sees another robot close to the ball, whether or not it is close itself.
format: tasknet-models/1
models:
  - name: RxRole_Supporter
    kind: task
    places: {t.RxMove_To_Empty_Spot: 1, t.RxGet_Ball: 0, p.NOT_Rx(&!Rx)CloseToBall: 0, p.Rx(|!Rx)CloseToBall: 0}
    transitions:
      go: {in: [t.RxMove_To_Empty_Spot], test: [p.NOT_Rx(&!Rx)CloseToBall], out: [t.RxGet_Ball]}
      back: {in: [t.RxGet_Ball], test: [p.Rx(|!Rx)CloseToBall], out: [t.RxMove_To_Empty_Spot]}
