# The PASS team in one file: `tasknet launch configs/examples/pass_launch.yaml` runs it,
# `--dry-run` prints the processes it would start. Options given on the command line win.
format: tasknet-launch/1
scenario: ../thesis/pass.yaml
world: gspn                     # gspn | ode (then field:)
episodes: 100
seed: 7
until: pass_success
max_time: 60
robots:                         # per-robot parameters: rates and weights of its models
  R1:
    rates: {PassBallToR2.s1: 2}   # R1's pass takes 0.5 s on average (R1PassBallToR2.s1)
faults:                         # what the fault injector does, on every link
  loss: 0.2
  delay: exponential:0.1
  # links:                      # and per link (the analysis has no model of a cut yet:
  #   R1-R2: {cut: "20:5"}      # such a run is measured, not predicted)
hosts: local                    # local | namespaces (a network namespace per process, root)
log_level: info                 # the robots' and the world's logs in OUT/logs
# out: DIR                      # relative to this file; here given with --out
