# The statistical engine: the exact analysis's questions answered by simulating the net's paths
# in process, with confidence intervals; and the intervals and two-sample tests the reports use.
add_library(tasknet_statistical
  src/intervals.cpp
  src/path_simulator.cpp
  src/plan.cpp
  src/transient_path.cpp
  src/batch_path.cpp
  src/simulate.cpp
  src/pieces.cpp
  src/exact_attempt.cpp
)
target_include_directories(tasknet_statistical PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(tasknet_statistical
  PUBLIC tasknet_analysis
  PRIVATE Boost::headers Threads::Threads)
