format: tasknet-scenario/1
name: phases_still
description: An Erlang-3 action (tests/data/phases/models.yaml) with the environment Still.
models: [models.yaml]
environment: [Still]
base: Plan
initial: [Ready, Away]
measures:
  there: "There"
episodes:
  end: "There"
