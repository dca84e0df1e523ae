# Phase chains (docs/model-format.md) with results known in closed form: Go reaches There after
# an Erlang-3 time of mean 1 s (two chain stages and its own exponential, each at rate 3), while
# Ready holds and the action runs.
format: tasknet-models/1
models:
  - name: Go
    kind: action
    places: {p.r.Ready: 0, p.Away: 0, p.e.There: 0}
    phases:
      w1: {rates: [3, 3], while: [p.r.Ready, p.Away]}
    transitions:
      s1: {rate: 3, after: w1, test: [p.r.Ready], in: [p.Away], out: [p.e.There]}
  - name: Stop
    kind: action
  - name: Wait
    kind: action
  # The environments: nothing happens (Still), Ready fails at 0.5 and comes back at 2 (Flip), or
  # an Abort that the task obeys comes at 0.5 and goes at 2 (Abort).
  - name: Still
    kind: environment
    places: {p.Ready: 0, p.Abort: 0}
  - name: Flip
    kind: environment
    places: {p.Ready: 0, p.NOT_Ready: 0}
    transitions:
      down: {rate: 0.5, in: [p.Ready], out: [p.NOT_Ready]}
      up: {rate: 2, in: [p.NOT_Ready], out: [p.Ready]}
  - name: Abort
    kind: environment
    places: {p.Abort: 0, p.NOT_Abort: 0}
    transitions:
      on: {rate: 0.5, in: [p.NOT_Abort], out: [p.Abort]}
      off: {rate: 2, in: [p.Abort], out: [p.NOT_Abort]}
  - name: Plan
    kind: task
    places: {a.Go: 1, a.Stop: 0, p.There: 0}
    transitions:
      done: {in: [a.Go], test: [p.There], out: [a.Stop]}
  - name: Interruptible
    kind: task
    places: {a.Go: 1, a.Wait: 0, a.Stop: 0, p.There: 0, p.Abort: 0, p.NOT_Abort: 0}
    transitions:
      done: {in: [a.Go], test: [p.There], out: [a.Stop]}
      pause: {in: [a.Go], test: [p.Abort], out: [a.Wait]}
      resume: {in: [a.Wait], test: [p.NOT_Abort], out: [a.Go]}
