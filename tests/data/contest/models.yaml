# Contests (docs/model-format.md) with results known in closed form: two robots work until
# done, each at rate 1 while the other does not work (`alone`), at 0.25 while it does
# (`contested`). Both start at once: the first finishes after 1/(2 · 0.25) = 2 s on average, the
# other then works alone, 1 s more: 3 s until both are done.
format: tasknet-models/1
models:
  - name: Field
    kind: environment
    places: {p.R1Done: 0, p.R2Done: 0}
  - name: RxPlay
    kind: task
    places: {a.RxWork: 1, a.RxRest: 0, p.RxDone: 0}
    transitions:
      done: {in: [a.RxWork], test: [p.RxDone], out: [a.RxRest]}
  - name: RxRest
    kind: action
  - name: R1Work
    kind: action
    places: {p.NOT_R1Done: 0, p.e.R1Done: 0}
    transitions:
      s1: {rate: 1, alone: [R2Work], in: [p.NOT_R1Done], out: [p.e.R1Done]}
      s2: {rate: 0.25, contested: [R2Work], in: [p.NOT_R1Done], out: [p.e.R1Done]}
  - name: R2Work
    kind: action
    places: {p.NOT_R2Done: 0, p.e.R2Done: 0}
    transitions:
      s1: {rate: 1, alone: [R1Work], in: [p.NOT_R2Done], out: [p.e.R2Done]}
      s2: {rate: 0.25, contested: [R1Work], in: [p.NOT_R2Done], out: [p.e.R2Done]}
  # The same with the lone work an Erlang-2 chain of mean 0.5 s that runs only while the other
  # robot does not work: 2 s, then 0.5 s, until both are done.
  - name: R1Chained
    kind: action
    places: {p.NOT_R1Done: 0, p.e.R1Done: 0}
    phases:
      w1: {rates: [4, 4], while: [p.NOT_R1Done], alone: [R2Chained]}
    transitions:
      s1: {weight: 1, after: w1, alone: [R2Chained], in: [p.NOT_R1Done], out: [p.e.R1Done]}
      s2: {rate: 0.25, contested: [R2Chained], in: [p.NOT_R1Done], out: [p.e.R1Done]}
  - name: R2Chained
    kind: action
    places: {p.NOT_R2Done: 0, p.e.R2Done: 0}
    phases:
      w1: {rates: [4, 4], while: [p.NOT_R2Done], alone: [R1Chained]}
    transitions:
      s1: {weight: 1, after: w1, alone: [R1Chained], in: [p.NOT_R2Done], out: [p.e.R2Done]}
      s2: {rate: 0.25, contested: [R1Chained], in: [p.NOT_R2Done], out: [p.e.R2Done]}
  - name: RxPlayChained
    kind: task
    places: {a.RxChained: 1, a.RxRest: 0, p.RxDone: 0}
    transitions:
      done: {in: [a.RxChained], test: [p.RxDone], out: [a.RxRest]}
  # R1 goes through an Erlang-3 time (two chain stages and its own exponential, rate 3 each) that
  # runs only while R2 does not pester it; R2 pesters while Noise holds (on at 0.5, off at 2).
  # Each time R2 starts, R1's chain starts again: the restart of tests/data/phases/flip.yaml.
  - name: Noise
    kind: environment
    places: {p.R1Done: 0, p.Noise: 0, p.NOT_Noise: 0}
    transitions:
      on: {rate: 0.5, in: [p.NOT_Noise], out: [p.Noise]}
      off: {rate: 2, in: [p.Noise], out: [p.NOT_Noise]}
  - name: R1Go
    kind: action
    places: {p.NOT_R1Done: 0, p.e.R1Done: 0}
    phases:
      w1: {rates: [3, 3], while: [p.NOT_R1Done], alone: [R2Pester]}
    transitions:
      s1: {rate: 3, after: w1, alone: [R2Pester], in: [p.NOT_R1Done], out: [p.e.R1Done]}
  - name: R2Pester
    kind: action
  - name: R1Plan
    kind: task
    places: {a.R1Go: 1, a.R1Rest: 0, p.R1Done: 0}
    transitions:
      done: {in: [a.R1Go], test: [p.R1Done], out: [a.R1Rest]}
  - name: R2Annoy
    kind: task
    places: {a.R2Rest: 1, a.R2Pester: 0, p.Noise: 0, p.NOT_Noise: 0}
    transitions:
      start: {in: [a.R2Rest], test: [p.Noise], out: [a.R2Pester]}
      stop: {in: [a.R2Pester], test: [p.NOT_Noise], out: [a.R2Rest]}
