format: tasknet-scenario/1
name: contest_work
description: Two robots that get in each other's way (tests/data/contest/models.yaml).
robots: 2
models: [models.yaml]
environment: [Field]
base: RxPlay
initial: []
measures:
  both: "R1Done && R2Done"
episodes:
  end: "R1Done && R2Done"
