# The tasks of configs/examples/late_listener.yaml: R2 speaks at once; R1 listens only once it is
# ready (R1Prepare, 1 s on average).
format: tasknet-models/1
models:
  - name: R1Prepare
    kind: action
    places: {p.NOT_R1Ready: 0, p.e.R1Ready: 0}
    transitions:
      s1: {rate: 1, in: [p.NOT_R1Ready], out: [p.e.R1Ready]}
  - name: R1StandBy
    kind: action
  - name: R2StandBy
    kind: action
  - name: R1Listen
    kind: task
    places:
      a.R1Prepare: 1
      m.R1RecvR2_Hello: 0
      a.R1StandBy: 0
      p.R1Ready: 0
      p.R1GotR2_Hello: 0
    transitions:
      ready: {in: [a.R1Prepare], test: [p.R1Ready], out: [m.R1RecvR2_Hello]}
      heard: {in: [m.R1RecvR2_Hello], test: [p.R1GotR2_Hello], out: [a.R1StandBy]}
  - name: R2Talk
    kind: task
    places:
      m.R2SendR1_Hello: 1
      a.R2StandBy: 0
      p.R2SentR1_Hello: 0
    transitions:
      done: {in: [m.R2SendR1_Hello], test: [p.R2SentR1_Hello], out: [a.R2StandBy]}
  - name: Team
    kind: task
    places: {t.R1Listen: 1, t.R2Talk: 1}
