# The team attack of configs/examples/team_attack.yaml in the GSPN world, as written and with the
# best policy of `tasknet optimise --maximise goal` (kick at once): the measured P(goal) of each
# against its prediction, and the measured improvement (tasknet report: the difference between
# the points, with its 99 % interval) against the predicted 0.117.
format: tasknet-experiment/1
scenario: ../examples/team_attack.yaml
world: gspn
episodes: 1000
seed: 2026
until: ended
sweep:
  policy: [as_written, kick]
