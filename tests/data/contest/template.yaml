format: tasknet-scenario/1
name: contest_template
description: Two robots of one template that get in each other's way (tests/data/contest/template_models.yaml).
robots: 2
models: [template_models.yaml]
environment: [RxField]
base: RxPlay
initial: []
measures:
  both: "R1Done && R2Done"
episodes:
  end: "R1Done && R2Done"
