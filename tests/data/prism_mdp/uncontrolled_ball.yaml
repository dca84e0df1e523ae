# Score_Goal with a ball that moves by itself and may roll into the own goal: the greatest and
# least probability of scoring over the decision `shoot`.
model: configs/thesis/score_goal_uncontrolled_ball.yaml
objective: goal
prism_max: 'Pmax=? [F "target"]'
prism_min: 'Pmin=? [F "target"]'
