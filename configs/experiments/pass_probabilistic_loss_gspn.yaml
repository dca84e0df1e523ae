# PASS with the probabilistic environment of Table 6.3, row 1 (the kicker can lose the ball), in
# the GSPN world, for four loss levels.
format: tasknet-experiment/1
scenario: ../thesis/pass_probabilistic.yaml
world: gspn
episodes: 400
seed: 2
set: [row=1]
until: pass_success
sweep:
  loss: [0, 0.1, 0.3, 0.5]
