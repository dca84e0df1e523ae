add_executable(tasknet_comm_tests
  faults_test.cpp
  comm_actions_test.cpp
  lossy_transport_test.cpp
  processes_test.cpp
  team_options_test.cpp
)
target_link_libraries(tasknet_comm_tests PRIVATE tasknet_comm tasknet_team_options CLI11::CLI11 tasknet_test_support nlohmann_json::nlohmann_json GTest::gtest_main)
# The lossy transport's classifier is internal to the library.
target_include_directories(tasknet_comm_tests PRIVATE ${CMAKE_SOURCE_DIR}/comm/src)
target_compile_definitions(tasknet_comm_tests PRIVATE
  TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  TASKNET_BINARY="$<TARGET_FILE:tasknet>")
add_dependencies(tasknet_comm_tests tasknet)
# Labels: dds (participants over real DDS), unit (the rest).
set(TASKNET_COMM_DDS "CommActions.*:Liveness.*:Malformed.*:Security.*:TransportLoss.*")
gtest_discover_tests(tasknet_comm_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-${TASKNET_COMM_DDS}"
                     PROPERTIES TIMEOUT 300 LABELS unit ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
gtest_discover_tests(tasknet_comm_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${TASKNET_COMM_DDS}"
                     PROPERTIES TIMEOUT 300 LABELS dds COST 10 ENVIRONMENT "${TASKNET_TEST_ENVIRONMENT}")
