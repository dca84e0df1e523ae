# Work handed to a Slurm cluster: batch scripts of job arrays, sbatch, squeue, scontrol, sacct and
# scancel called as programs (no scheduler of TaskNet's own), and the states of the tasks read back.
add_library(tasknet_cluster src/slurm.cpp)
target_include_directories(tasknet_cluster PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_cluster PUBLIC tasknet_core PRIVATE tasknet_process)
