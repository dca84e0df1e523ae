add_executable(tasknet_runtime_tests
  child_test.cpp
  cli_test.cpp
  executor_test.cpp
  conformance_test.cpp
  robot_processes_test.cpp
  launch_test.cpp
  identify_test.cpp
  team_identify_test.cpp
  hostile_input_test.cpp
  lint_test.cpp
  tutorial_test.cpp
  readme_test.cpp
  monitor_test.cpp
  monitor_view_test.cpp
  slurm_test.cpp
)
target_link_libraries(tasknet_runtime_tests PRIVATE tasknet_launch tasknet_monitor tasknet_robot
  tasknet_runs tasknet_executor tasknet_sim_ode tasknet_process tasknet_test_support
  nlohmann_json::nlohmann_json GTest::gtest_main)
# The monitor's view is tested from its private headers (runtime/monitor/src).
target_include_directories(tasknet_runtime_tests PRIVATE ${CMAKE_SOURCE_DIR}/runtime)
target_compile_definitions(tasknet_runtime_tests PRIVATE
  TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TASKNET_BINARY="$<TARGET_FILE:tasknet>"
  TASKNET_ROBOT="$<TARGET_FILE:tasknet-robot>"
  TASKNET_SIM="$<TARGET_FILE:tasknet-sim>"
  TASKNET_VERSION_TEXT="${PROJECT_VERSION}")
add_dependencies(tasknet_runtime_tests tasknet tasknet-robot tasknet-sim)
# Labels: dds (tests that start DDS participants: processes of a team, launches), system (the
# field system test), unit (the rest, so that a new suite runs even if it is not listed).
set(TASKNET_RUNTIME_DDS
    "RobotProcesses.*:Launch.*:Experiment.*:Identify.*:TeamIdentify.*:Tutorial.*:Cli.*:Readme.*:Monitor.*:Slurm.*")
gtest_discover_tests(tasknet_runtime_tests DISCOVERY_TIMEOUT 60
                     TEST_FILTER "-${TASKNET_RUNTIME_DDS}:TeamIdentify.ThePass*"
                     PROPERTIES TIMEOUT 300 LABELS unit ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
gtest_discover_tests(tasknet_runtime_tests DISCOVERY_TIMEOUT 60
                     TEST_FILTER "${TASKNET_RUNTIME_DDS}-TeamIdentify.ThePass*"
                     PROPERTIES TIMEOUT 300 LABELS dds COST 10 ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
# The field system test runs minutes of simulated robots. COST orders a fresh build's run, which
# has no timings yet: the longest test first, then the tests of processes, then the rest, so that
# the second core is never left waiting on the longest at the end (1,394 s of tests took 906 s
# on two cores when it started last, 728 s in the order of a run with timings).
gtest_discover_tests(tasknet_runtime_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "TeamIdentify.ThePass*"
                     PROPERTIES TIMEOUT 3000 LABELS system COST 1000 ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
