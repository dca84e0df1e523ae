# An opponent that takes the ball from a robot holding it and scores in the robot's own goal (not
# a thesis model: the example of docs/optimise.md). Its defender waits near its goal: there it
# takes the ball at rate 1, elsewhere at rate 0.05.
format: tasknet-models/1
models:
  - name: RxIntercepted
    kind: environment
    places: {p.RxHasBall: 0, p.NOT_RxHasBall: 0, p.BallNearOwnGoal: 0, p.BallMidField: 0, p.BallNearOppGoal: 0, p.BallOwnGoal: 0}
    transitions:
      near_own: {rate: 0.05, in: [p.RxHasBall, p.BallNearOwnGoal], out: [p.NOT_RxHasBall, p.BallOwnGoal]}
      mid: {rate: 0.05, in: [p.RxHasBall, p.BallMidField], out: [p.NOT_RxHasBall, p.BallOwnGoal]}
      near_opp: {rate: 1, in: [p.RxHasBall, p.BallNearOppGoal], out: [p.NOT_RxHasBall, p.BallOwnGoal]}
