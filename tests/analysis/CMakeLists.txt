add_executable(tasknet_analysis_tests
  label_test.cpp
)
target_link_libraries(tasknet_analysis_tests PRIVATE tasknet_analysis GTest::gtest_main)
target_compile_definitions(tasknet_analysis_tests PRIVATE
  TASKNET_SHARED_DIR="${TASKNET_SHARED_DIR}"
  TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(tasknet_analysis_tests DISCOVERY_TIMEOUT 60)
