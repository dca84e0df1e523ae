add_executable(tasknet_analysis_tests
  label_test.cpp
  program_test.cpp
  sparse_test.cpp
  ctmc_test.cpp
  mcc_test.cpp
  net_io_test.cpp
  measures_test.cpp
  state_space_test.cpp
  prism_test.cpp
  prism_reference_test.cpp
  framework_test.cpp
  identification_test.cpp
  phases_test.cpp
  inhibitor_test.cpp
  differential_test.cpp
  queries_test.cpp
  symmetry_test.cpp
  coverage_test.cpp
  simulate_test.cpp
  switch_search_test.cpp
  mdp_test.cpp
)
target_link_libraries(tasknet_analysis_tests PRIVATE tasknet_framework tasknet_statistical tasknet_test_support Eigen3::Eigen GTest::gtest_main)
target_compile_definitions(tasknet_analysis_tests PRIVATE
  TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(tasknet_analysis_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
