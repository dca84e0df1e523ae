# A mapping merged into itself (YAML's '<<' key).
format: tasknet-scenario/1
models: [models/tasks.yaml]
defaults: &c {x: 1, <<: *c}
base: RxTask
