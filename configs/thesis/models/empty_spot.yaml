# RxMove_To_Empty_Spot (thesis Fig. 6.18b, missing; reconstructed from §6.2.2): it keeps one
# supporter near the own goal and one near the opponent goal: a standing supporter goes to defend
# if nobody else is near the own goal, otherwise forward if nobody is near the opponent goal; it
# stands by once there or once another robot got there.
format: tasknet-models/1
models:
  - name: RxMove_To_Empty_Spot
    kind: task
    places:
      a.RxStandBy: 1
      a.RxMove2NearOwnGoal: 0
      a.RxMove2NearOppGoal: 0
      p.RxNearOwnGoal: 0
      p.NOT_RxNearOwnGoal: 0
      p.RxNearOppGoal: 0
      p.NOT_RxNearOppGoal: 0
      p.NOT_(&!Rx)NearOwnGoal: 0
      p.NOT_(&!Rx)NearOppGoal: 0
      p.(|!Rx)NearOwnGoal: 0
      p.(|!Rx)NearOppGoal: 0
    transitions:
      defend: {in: [a.RxStandBy], test: [p.NOT_RxNearOwnGoal, p.NOT_(&!Rx)NearOwnGoal], out: [a.RxMove2NearOwnGoal]}
      forward: {in: [a.RxStandBy], test: [p.NOT_RxNearOppGoal, p.NOT_(&!Rx)NearOppGoal, p.(|!Rx)NearOwnGoal], out: [a.RxMove2NearOppGoal]}
      defending: {in: [a.RxMove2NearOwnGoal], test: [p.RxNearOwnGoal], out: [a.RxStandBy]}
      defended: {in: [a.RxMove2NearOwnGoal], test: [p.(|!Rx)NearOwnGoal], out: [a.RxStandBy]}
      forwarding: {in: [a.RxMove2NearOppGoal], test: [p.RxNearOppGoal], out: [a.RxStandBy]}
      forwarded: {in: [a.RxMove2NearOppGoal], test: [p.(|!Rx)NearOppGoal], out: [a.RxStandBy]}
