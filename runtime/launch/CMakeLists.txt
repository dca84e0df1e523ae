add_library(tasknet_launch
  src/team_process.cpp
  src/launcher.cpp
  src/launch_file.cpp
  src/prediction.cpp
  src/netns.cpp
  src/lock_file.cpp
  src/domain_lock.cpp
  src/out_lock.cpp
  src/run_record.cpp
  src/experiment.cpp
  src/report.cpp
  src/report_parts.cpp
  src/report_identification.cpp
  src/report_differences.cpp
  src/identify.cpp
  src/lint.cpp
)
target_include_directories(tasknet_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                          PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tasknet_launch
  PUBLIC tasknet_framework tasknet_statistical tasknet_runs tasknet_team_options tasknet_cluster
         nlohmann_json::nlohmann_json
  PRIVATE tasknet_monitor tasknet_executor tasknet_comm tasknet_process tasknet_field_config
          yaml-cpp)
target_compile_definitions(tasknet_launch PRIVATE TASKNET_VERSION="${PROJECT_VERSION}")
