# The net of ../retry_loop.yaml. From `ready` the decision `how` tries (quick, risky) or aims
# (slow, safe); a failed quick try goes back to `ready`; `wait` loops through `idle` and back;
# `dither` goes back to `ready` through `ponder` in zero time (a loop of vanishing markings).
format: tasknet-net/1
places: {ready: 1, quick: 0, aim: 0, idle: 0, goal: 0, lost: 0, bounce: 0, ponder: 0}
transitions:
  try: {weight: 2, decision: how, in: [ready], out: [quick]}
  careful: {weight: 1, decision: how, in: [ready], out: [aim]}
  wait: {weight: 1, decision: how, in: [ready], out: [idle]}
  dither: {weight: 1, decision: how, in: [ready], out: [ponder]}
  resume: {weight: 1, in: [ponder], out: [ready]}
  back: {rate: 0.5, in: [idle], out: [ready]}
  hit: {rate: 3, in: [quick], out: [goal]}
  miss: {rate: 2, in: [quick], out: [bounce]}
  lose: {rate: 1, in: [quick], out: [lost]}
  rebound: {weight: 1, in: [bounce], out: [ready]}
  steady: {rate: 1, in: [aim], out: [goal]}
  slip: {rate: 0.25, in: [aim], out: [lost]}
