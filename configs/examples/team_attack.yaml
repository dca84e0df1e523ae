format: tasknet-scenario/1
name: team_attack
source: "Thesis §6.2.2's coordinated soccer with an opponent; the decision of §8.2"
description: >
  Two robots of the coordinated soccer play until someone scores: the robot that gets the ball
  attacks (RxRole_Attacker: dribble towards the goal first, t3, or kick at once, t4 — the
  decision `shoot`), while an opponent takes the ball from a robot holding it and scores in the
  team's own goal: its defender near its goal takes it at rate 1, elsewhere at rate 0.05. Written with the thesis's 50/50 weights; `tasknet optimise
  configs/examples/team_attack.yaml --maximise goal` finds the best choice for each robot.
assumptions:
  - The coordinated soccer's models (configs/thesis/models), two robots, perfect information
    (case A), no ball reset, and the opponent of models/opponent.yaml.
robots: 2
models: [../thesis/models/multi_robot.yaml, ../thesis/models/soccer_tasks.yaml, ../thesis/models/empty_spot.yaml, ../thesis/models/supporter_perfect.yaml, models/opponent.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, RxIntercepted]
base: RxCoordinated_Soccer
initial: [BallMidField, RxMidField, RxSeeBall]
measures:
  goal: BallOppGoal
  own_goal: BallOwnGoal
  ended: "BallOppGoal || BallOwnGoal"
episodes:
  end: "BallOppGoal || BallOwnGoal"
times: "0:60:1"
variants:
  # --set policy=kick: the best policy `tasknet optimise --maximise goal` finds (kick at once),
  # written as weights; as_written is the plan above.
  policy:
    as_written: {}
    kick:
      weights: {R1Role_Attacker.t3: 0, R1Role_Attacker.t4: 1, R2Role_Attacker.t3: 0, R2Role_Attacker.t4: 1}
