format: tasknet-experiment/1
world: gspn
