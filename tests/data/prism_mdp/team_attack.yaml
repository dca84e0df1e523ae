# Two robots of the coordinated soccer against an opponent, each with its own decision `shoot`:
# P(the team scores before the opponent), over 608 markings (256 vanishing, where the decisions
# are taken together with the plan's other immediate transitions).
model: configs/examples/team_attack.yaml
objective: 'P=? [!"own_goal" U "goal"]'
prism_max: 'Pmax=? [!"avoid" U "target"]'
prism_min: 'Pmin=? [!"avoid" U "target"]'
