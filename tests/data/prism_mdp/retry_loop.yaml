# A net with end components: a decision between trying (a risky step that may return to the
# decision) and waiting (a loop that never reaches the goal, so the least probability is 0 and
# a zero-time loop between vanishing markings (dithering for ever is a policy too).
model: tests/data/prism_mdp/nets/retry_loop.yaml
objective: 'P=? [F goal]'
prism_max: 'Pmax=? [F "target"]'
prism_min: 'Pmin=? [F "target"]'
