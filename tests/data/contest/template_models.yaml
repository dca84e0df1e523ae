# A template whose instances get in each other's way (docs/model-format.md, contests): each
# robot works until done, at rate 1 while no other robot works, at 0.25 while one does ("!Rx" in
# a rival's name: every other robot's instance). Both start at once: 2 s until the first is
# done, 1 s more for the other.
format: tasknet-models/1
models:
  - name: RxField
    kind: environment
    places: {p.RxDone: 0}
  - name: RxPlay
    kind: task
    places: {a.RxWork: 1, a.RxRest: 0, p.RxDone: 0}
    transitions:
      done: {in: [a.RxWork], test: [p.RxDone], out: [a.RxRest]}
  - name: RxRest
    kind: action
  - name: RxWork
    kind: action
    places: {p.NOT_RxDone: 0, p.e.RxDone: 0}
    transitions:
      s1: {rate: 1, alone: ["!RxWork"], in: [p.NOT_RxDone], out: [p.e.RxDone]}
      s2: {rate: 0.25, contested: ["!RxWork"], in: [p.NOT_RxDone], out: [p.e.RxDone]}
