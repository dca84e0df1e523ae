format: tasknet-experiment/1
scenario: ../../../../configs/thesis/pass.yaml
world: gspn
sweep: {{loss: 1}: [0, 0.5]}
