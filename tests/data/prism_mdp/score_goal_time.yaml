# Score_Goal's switch (t3 dribble first, t4 kick at once) as the decision `shoot`: the least and
# the greatest mean time to score. The ball always ends in the goal, so both are finite.
model: configs/thesis/score_goal.yaml
objective: 'T=? [F goal]'
prism_max: 'Rmax=? [F "target"]'
prism_min: 'Rmin=? [F "target"]'
