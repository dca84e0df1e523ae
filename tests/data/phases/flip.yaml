format: tasknet-scenario/1
name: phases_flip
description: An Erlang-3 action (tests/data/phases/models.yaml) with the environment Flip.
models: [models.yaml]
environment: [Flip]
base: Plan
initial: [Ready, Away]
measures:
  there: "There"
episodes:
  end: "There"
