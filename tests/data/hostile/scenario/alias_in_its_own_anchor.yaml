# A robot list that contains itself: an endless tree to every reader that walks it.
format: tasknet-scenario/1
models: [models/tasks.yaml]
robots: &r [R1, *r]
base: RxTask
