add_executable(tasknet_runtime_tests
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
)
target_link_libraries(tasknet_runtime_tests PRIVATE tasknet_runtime tasknet_sim_ode tasknet_test_support
  nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(tasknet_runtime_tests PRIVATE
  TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TASKNET_BINARY="$<TARGET_FILE:tasknet>"
  TASKNET_ROBOT="$<TARGET_FILE:tasknet-robot>"
  TASKNET_SIM="$<TARGET_FILE:tasknet-sim>")
add_dependencies(tasknet_runtime_tests tasknet tasknet-robot tasknet-sim)
gtest_discover_tests(tasknet_runtime_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-TeamIdentify.ThePass*"
                     PROPERTIES TIMEOUT 300 ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
# The field system test runs minutes of simulated robots.
gtest_discover_tests(tasknet_runtime_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "TeamIdentify.ThePass*"
                     PROPERTIES TIMEOUT 3000 LABELS system ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
