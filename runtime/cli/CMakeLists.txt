add_library(tasknet_cli
  src/cli.cpp
  src/slurm_options.cpp
  src/slurm_simulation.cpp
  src/console.cpp
  src/net_commands.cpp
  src/optimise_command.cpp
  src/engine_options.cpp
  src/sweep_plot.cpp
  src/comm_commands.cpp
  src/trace_commands.cpp
  src/launch_commands.cpp
  src/monitor_command.cpp
)
target_include_directories(tasknet_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tasknet_cli
  PUBLIC tasknet_comm
  PRIVATE tasknet_launch tasknet_team_options tasknet_monitor tasknet_runs tasknet_executor
          tasknet_framework
          tasknet_statistical CLI11::CLI11
          nlohmann_json::nlohmann_json)
target_compile_definitions(tasknet_cli PRIVATE TASKNET_VERSION="${PROJECT_VERSION}")
