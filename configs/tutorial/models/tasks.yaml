# The tasks of the tutorial's plan (docs/tutorial.md): R1 tells R2 to go to a spot and waits for
# R2's confirmation; R2 waits for the order, goes, and confirms.
#
# A communication action is a memory place named m.<sender>Send<receiver>_<message> or
# m.<receiver>Recv<sender>_<message>; the expansion adds its predicates (here p.R1SentR2_GoToSpot,
# p.R2GotR1_GoToSpot, ...) and every place a transition reads must be declared in the task.
format: tasknet-models/1
models:
  - name: R1Command
    kind: task
    places:
      m.R1SendR2_GoToSpot: 1
      m.R1RecvR2_AtSpot: 0
      a.R1StandBy: 0
      p.R1SentR2_GoToSpot: 0
      p.R1GotR2_AtSpot: 0
    transitions:
      ordered: {in: [m.R1SendR2_GoToSpot], test: [p.R1SentR2_GoToSpot], out: [m.R1RecvR2_AtSpot]}
      confirmed: {in: [m.R1RecvR2_AtSpot], test: [p.R1GotR2_AtSpot], out: [a.R1StandBy]}
  - name: R2Obey
    kind: task
    places:
      m.R2RecvR1_GoToSpot: 1
      a.R2Go2Spot: 0
      m.R2SendR1_AtSpot: 0
      a.R2StandBy: 0
      p.R2GotR1_GoToSpot: 0
      p.R2AtSpot: 0
      p.R2SentR1_AtSpot: 0
    transitions:
      go: {in: [m.R2RecvR1_GoToSpot], test: [p.R2GotR1_GoToSpot], out: [a.R2Go2Spot]}
      arrived: {in: [a.R2Go2Spot], test: [p.R2AtSpot], out: [m.R2SendR1_AtSpot]}
      reported: {in: [m.R2SendR1_AtSpot], test: [p.R2SentR1_AtSpot], out: [a.R2StandBy]}
  - name: Mission
    kind: task
    places: {t.R1Command: 1, t.R2Obey: 1}
