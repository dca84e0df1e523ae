# The actions of the tutorial's plan (docs/tutorial.md). An action model says how the world changes
# while the action runs: Go2Spot makes R2AtSpot true at rate 0.5 (2 s on average). StandBy
# changes nothing, so it has no places.
format: tasknet-models/1
models:
  - name: R2Go2Spot
    kind: action
    places: {p.NOT_R2AtSpot: 0, p.e.R2AtSpot: 0}
    transitions:
      s1: {rate: 0.5, in: [p.NOT_R2AtSpot], out: [p.e.R2AtSpot]}
  - name: R1StandBy
    kind: action
  - name: R2StandBy
    kind: action
