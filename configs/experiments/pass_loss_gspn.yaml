# PASS (thesis §6.2.1, deterministic environment of Table 6.2) in the GSPN world: the measured
# success must agree with the analyser's 1 − p for every loss level.
format: tasknet-experiment/1
scenario: ../thesis/pass.yaml
world: gspn
episodes: 400
seed: 1
until: pass_success
sweep:
  loss: [0, 0.1, 0.3, 0.5]
