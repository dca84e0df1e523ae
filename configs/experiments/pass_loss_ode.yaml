# The demo: PASS on the ODE field for four loss levels. Physics decides the actions' outcomes, so
# the hand-written models' prediction and the measurement disagree; `tasknet experiment FILE
# --identified DIR/scenario.yaml` predicts every point with identified models too (scripts/demo).
# Episodes run to max_time (no stall cut), the horizon the predictions use.
format: tasknet-experiment/1
scenario: ../thesis/pass.yaml
world: ode
episodes: 100
seed: 3
until: pass_success
max_time: 30
sweep:
  loss: [0, 0.1, 0.3, 0.5]
