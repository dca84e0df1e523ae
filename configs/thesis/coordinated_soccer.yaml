format: tasknet-scenario/1
name: coordinated_soccer
source: "Thesis §6.2.2, Fig. 4.7, 4.9, 4.10, 6.15–6.19; results Table 6.4"
description: >
  Three robots play continuously (a scored ball is put back in the midfield): one attacks, the
  others support, and a supporter goes for the ball only when no other robot is close to it.
  Cases (--set case=A|B|C): A no observation failures; B observation delays of CloseToBall
  (rate 10); C observation delays and errors (s 10, f 0.5). A_literal, B_literal, C_literal: the
  same cases under the literal reading of the supporter, the observations and the empty spot. The measures are the steady-state
  probabilities of k robots trying to catch the ball (running CatchBall).
assumptions:
  - Models reconstructed from the text; see models/multi_robot.yaml and models/soccer_tasks.yaml.
  - The environment has no stochastic transitions (§6.2.2) except BallReset (rate 1, assumed).
  - The robots start in the midfield with the ball, none close to it.
  - "On the ODE field every robot sees the ball wherever it is (--field
    configs/field/msl_omnidirectional.yaml): the models have no action that looks for a lost ball."
robots: 3
models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_spot.yaml, models/supporter_perfect.yaml]
environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, BallReset]
base: RxCoordinated_Soccer
initial: [BallMidField, RxMidField, RxSeeBall]   # Rx: every robot's (any number of robots)
episodes:
  # The field puts a scored ball back by itself: identification keeps BallReset as written.
  environment: [BallReset]
measures:   # sum(Rx: …) over every robot: the same names for --robots N
  catchers_0: "sum(Rx: #action.RxCatchBall) == 0"
  catchers_1: "sum(Rx: #action.RxCatchBall) == 1"
  catchers_2: "sum(Rx: #action.RxCatchBall) == 2"
  catchers_3: "sum(Rx: #action.RxCatchBall) == 3"
  catchers_ge2: "sum(Rx: #action.RxCatchBall) >= 2"
variants:
  case:
    A: {}
    B:
      models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_spot.yaml, models/supporter_observed.yaml]
      environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, BallReset, "RxObserves!Rx.CloseToBallDelay"]
    C:
      models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_spot.yaml, models/supporter_observed.yaml]
      environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, BallReset, "RxObserves!Rx.CloseToBallErrors"]
    # The literal reading of three points the missing figures decide (docs/thesis-results.md,
    # Table 6.4): a supporter goes back as soon as another robot is close to the ball, whether or
    # not it is close itself; one observation model per robot, seen by the others at once; an
    # empty spot is a zone no other robot is in (Move2NearOwnGoal, Move2MidField, Move2NearOppGoal).
    A_literal:
      models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_zone.yaml, models/supporter_literal_perfect.yaml]
    B_literal:
      models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_zone.yaml, models/supporter_literal_observed.yaml]
      environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, BallReset, "RxSeen.CloseToBallDelay"]
    C_literal:
      models: [models/multi_robot.yaml, models/soccer_tasks.yaml, models/empty_zone.yaml, models/supporter_literal_observed.yaml]
      environment: [BallPosition, RxPosition, RxHasBall, RxCloseToBall, BallReset, "RxSeen.CloseToBallErrors"]
