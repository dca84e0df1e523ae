add_subdirectory(process)

add_library(tasknet_runtime
  src/cli/cli.cpp
  src/cli/console.cpp
  src/cli/net_commands.cpp
  src/cli/engine_options.cpp
  src/cli/sweep_plot.cpp
  src/cli/comm_commands.cpp
  src/cli/trace_commands.cpp
  src/cli/launch_commands.cpp
  src/cli/monitor_command.cpp
  src/launch/child.cpp
  src/launch/episodes.cpp
  src/launch/launcher.cpp
  src/launch/launch_file.cpp
  src/launch/prediction.cpp
  src/launch/point_measures.cpp
  src/launch/netns.cpp
  src/launch/domain_lock.cpp
  src/launch/out_lock.cpp
  src/launch/lock_file.cpp
  src/launch/experiment.cpp
  src/launch/report.cpp
  src/launch/report_parts.cpp
  src/launch/report_identification.cpp
  src/launch/identify.cpp
  src/launch/team_record.cpp
  src/lint/lint.cpp
  src/executor/executor.cpp
  src/executor/trace.cpp
  src/robot/robot_process.cpp
  src/collector/collector.cpp
  src/monitor/team_view.cpp
  src/monitor/predicate_line.cpp
  src/monitor/net_drawing.cpp
  src/monitor/page.cpp
  src/monitor/page_server.cpp
  src/monitor/monitor.cpp
)
# The monitor: Graphviz lays the net out, cpp-httplib serves the page (Debian's packages).
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_include_directories(tasknet_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tasknet_runtime
  PUBLIC tasknet_framework tasknet_statistical tasknet_comm
  PRIVATE tasknet_process tasknet_sim_ode CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json yaml-cpp
          PkgConfig::GVC PkgConfig::HTTPLIB)
target_compile_definitions(tasknet_runtime PRIVATE TASKNET_VERSION="${PROJECT_VERSION}")

