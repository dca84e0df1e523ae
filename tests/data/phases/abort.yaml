format: tasknet-scenario/1
name: phases_abort
description: An Erlang-3 action (tests/data/phases/models.yaml) with the environment Abort.
models: [models.yaml]
environment: [Abort]
base: Interruptible
initial: [Ready, Away]
measures:
  there: "There"
episodes:
  end: "There"
