# The runtime, one target per role; each depends only on the ones listed before it:
#   process   child processes (start, signal, stop, reap): the launcher's and the tests'
#   executor  the plan executor, its traces and the data collector: what a robot runs
#   robot     the robot process (tasknet-robot): executor and comm, nothing of the operator's side
#   runs      run directories read back: team records, episodes, measured points, statistics
#   cluster   work handed to Slurm: job-array scripts, sbatch/squeue/scontrol/scancel
#   monitor   the live and replay page of a team (Graphviz lays the net out, cpp-httplib serves)
#   launch    launch, experiment, identify, report and lint: the operator's side
#   cli       the commands of `tasknet`
add_subdirectory(process)
add_subdirectory(executor)
add_subdirectory(robot)
add_subdirectory(runs)
add_subdirectory(cluster)
add_subdirectory(monitor)
add_subdirectory(launch)
add_subdirectory(cli)
