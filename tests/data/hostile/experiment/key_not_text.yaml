format: tasknet-experiment/1
scenario: ../../../../configs/thesis/pass.yaml
world: gspn
[episodes]: 3
