# The demo: PASS on the ODE soccer field for four loss levels. Physics decides the actions'
# outcomes, so the prediction of the hand-written models and the measurement may disagree.
format: tasknet-experiment/1
scenario: ../thesis/pass.yaml
world: ode
episodes: 100
seed: 3
until: pass_success
max_time: 60
sweep:
  loss: [0, 0.1, 0.3, 0.5]
