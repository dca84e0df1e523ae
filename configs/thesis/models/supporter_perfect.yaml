# RxRole_Supporter (thesis Fig. 4.7, §4.2): go for the ball only when no other robot is close to
# it; go back to an empty spot as soon as one is. Perfect information: the robots' own predicates.
format: tasknet-models/1
models:
  - name: RxRole_Supporter
    kind: task
    places: {t.RxMove_To_Empty_Spot: 1, t.RxGet_Ball: 0, p.NOT_(&!Rx)CloseToBall: 0, p.(|!Rx)CloseToBall: 0, p.NOT_RxCloseToBall: 0}
    transitions:
      go: {in: [t.RxMove_To_Empty_Spot], test: [p.NOT_(&!Rx)CloseToBall], out: [t.RxGet_Ball]}
      back: {in: [t.RxGet_Ball], test: [p.(|!Rx)CloseToBall, p.NOT_RxCloseToBall], out: [t.RxMove_To_Empty_Spot]}
