format: tasknet-scenario/1
name: contest_pestered
description: A chain that starts again whenever another robot's action starts (tests/data/contest/models.yaml).
robots: 2
models: [models.yaml]
environment: [Noise]
base: [R1Plan, R2Annoy]
initial: []
measures:
  done: "R1Done"
episodes:
  end: "R1Done"
