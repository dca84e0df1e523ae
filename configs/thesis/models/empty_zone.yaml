# RxMove_To_Empty_Spot, the literal reading (thesis §6.2.2: "The supporting robots try to move to
# an empty spot in the field", with the actions Move2NearOwnGoal, Move2MidField and
# Move2NearOppGoal): a supporter that shares its zone with another robot moves to a zone where no
# other robot is (one of the two at random when both are empty); it stands by once there, or once
# another robot got there first, and stands by while alone in its zone.
format: tasknet-models/1
models:
  - name: RxMove_To_Empty_Spot
    kind: task
    places:
      a.RxStandBy: 1
      a.RxMove2NearOwnGoal: 0
      a.RxMove2MidField: 0
      a.RxMove2NearOppGoal: 0
      p.RxNearOwnGoal: 0
      p.RxMidField: 0
      p.RxNearOppGoal: 0
      p.(|!Rx)NearOwnGoal: 0
      p.(|!Rx)MidField: 0
      p.(|!Rx)NearOppGoal: 0
      p.NOT_(&!Rx)NearOwnGoal: 0
      p.NOT_(&!Rx)MidField: 0
      p.NOT_(&!Rx)NearOppGoal: 0
    transitions:
      own_to_mid: {in: [a.RxStandBy], test: [p.RxNearOwnGoal, p.(|!Rx)NearOwnGoal, p.NOT_(&!Rx)MidField], out: [a.RxMove2MidField]}
      own_to_opp: {in: [a.RxStandBy], test: [p.RxNearOwnGoal, p.(|!Rx)NearOwnGoal, p.NOT_(&!Rx)NearOppGoal], out: [a.RxMove2NearOppGoal]}
      mid_to_own: {in: [a.RxStandBy], test: [p.RxMidField, p.(|!Rx)MidField, p.NOT_(&!Rx)NearOwnGoal], out: [a.RxMove2NearOwnGoal]}
      mid_to_opp: {in: [a.RxStandBy], test: [p.RxMidField, p.(|!Rx)MidField, p.NOT_(&!Rx)NearOppGoal], out: [a.RxMove2NearOppGoal]}
      opp_to_own: {in: [a.RxStandBy], test: [p.RxNearOppGoal, p.(|!Rx)NearOppGoal, p.NOT_(&!Rx)NearOwnGoal], out: [a.RxMove2NearOwnGoal]}
      opp_to_mid: {in: [a.RxStandBy], test: [p.RxNearOppGoal, p.(|!Rx)NearOppGoal, p.NOT_(&!Rx)MidField], out: [a.RxMove2MidField]}
      at_own: {in: [a.RxMove2NearOwnGoal], test: [p.RxNearOwnGoal], out: [a.RxStandBy]}
      taken_own: {in: [a.RxMove2NearOwnGoal], test: [p.(|!Rx)NearOwnGoal], out: [a.RxStandBy]}
      at_mid: {in: [a.RxMove2MidField], test: [p.RxMidField], out: [a.RxStandBy]}
      taken_mid: {in: [a.RxMove2MidField], test: [p.(|!Rx)MidField], out: [a.RxStandBy]}
      at_opp: {in: [a.RxMove2NearOppGoal], test: [p.RxNearOppGoal], out: [a.RxStandBy]}
      taken_opp: {in: [a.RxMove2NearOppGoal], test: [p.(|!Rx)NearOppGoal], out: [a.RxStandBy]}
