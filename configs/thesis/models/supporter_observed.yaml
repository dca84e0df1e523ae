# RxRole_Supporter deciding on observations (thesis Fig. 4.3): robot Rx's view Rx<Ry>CloseToBall
# of every other robot's CloseToBall, updated by the observation models of Fig. 4.9 / 4.10.
# A supporter that is itself close to the ball keeps going for it: without this, two robots that
# reached the ball before seeing each other would each leave it to the other for ever (a deadlock
# the thesis does not have, §6.2.2.1).
format: tasknet-models/1
models:
  - name: RxRole_Supporter
    kind: task
    places: {t.RxMove_To_Empty_Spot: 1, t.RxGet_Ball: 0, p.NOT_Rx(&!Rx)CloseToBall: 0, p.Rx(|!Rx)CloseToBall: 0, p.NOT_RxCloseToBall: 0}
    transitions:
      go: {in: [t.RxMove_To_Empty_Spot], test: [p.NOT_Rx(&!Rx)CloseToBall], out: [t.RxGet_Ball]}
      back: {in: [t.RxGet_Ball], test: [p.Rx(|!Rx)CloseToBall, p.NOT_RxCloseToBall], out: [t.RxMove_To_Empty_Spot]}
