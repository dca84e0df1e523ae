# The three-robot coordinated soccer (351 tangible states behind 3,160 vanishing markings;
# priorities, weights, test arcs): measure names as labels, the long-run shares.
model: configs/thesis/coordinated_soccer.yaml
set: [case=B]
labels: [catchers_0, catchers_1, catchers_ge2, catchers_3, "scored=#p.BallOppGoal > 0", "r1ball=R1HasBall"]
rewards: ["catching=E[#action.R1CatchBall + #action.R2CatchBall + #action.R3CatchBall]",
          "goals=T(BallReset.reset_opp)", "time=E[1]"]
properties:
  - tasknet: 'P=? [F<=5 "scored"]'
  - tasknet: 'P=? [F[2,6] "catchers_ge2"]'
  - tasknet: 'P=? [F>=3 "r1ball"]'
  - tasknet: 'P=? [!"scored" U<=10 "catchers_ge2"]'
  - tasknet: 'P=? ["catchers_0" U "catchers_1"]'
  - tasknet: 'P=? ["catchers_0" U[1,2] "catchers_1"]'
  - tasknet: 'P=? [G<=4 !"catchers_ge2"]'
  - tasknet: 'P=? [G[1,3] "catchers_0"]'
  - tasknet: 'P=? [X "catchers_1"]'
  - tasknet: 'S=? ["catchers_ge2"]'
  - tasknet: 'S=? ["catchers_1"]'
  - tasknet: 'T=? [F "scored"]'
    prism: 'R{"time"}=? [F "scored"]'
  - tasknet: 'R{"catching"}=? [S]'
  - tasknet: 'R{"catching"}=? [C<=10]'
  - tasknet: 'R{"catching"}=? [I=2]'
  - tasknet: 'R{"goals"}=? [S]'
  - tasknet: 'R{"goals"}=? [C<=20]'
  - tasknet: 'R{"catching"}=? [F "scored"]'
  - tasknet: 'S<=0.05 ["catchers_ge2"]'
  - tasknet: 'P>0.5 [F<=5 "scored"]'
  # A filter evaluates its property from each state it ranges over: the 192 with three catchers
  # (a linear solve from each of 18,243 states would be slow: T and S from the initial state).
  - tasknet: 'filter(max, P=? [F<=1 "scored"], "catchers_3")'
  - tasknet: 'filter(min, T=? [F "scored"], "init")'
    prism: 'filter(min, R{"time"}=? [F "scored"], "init")'
  - tasknet: 'filter(avg, S=? ["catchers_ge2"], "init")'
  - tasknet: 'filter(count, "catchers_ge2")'
  - tasknet: 'filter(forall, P<0.5 [F<=0.5 "scored"], "catchers_3")'
  - tasknet: 'filter(exists, "catchers_ge2" && "scored")'
    prism: 'filter(exists, "catchers_ge2" & "scored")'
  - tasknet: 'filter(first, P=? [F<=2 "scored"], "catchers_3")'
