# Benchmarks: built by default, run by hand (bench/README.md). They are not tests.
add_executable(bench_kanban kanban.cpp)
target_link_libraries(bench_kanban PRIVATE tasknet_analysis)
target_compile_definitions(bench_kanban PRIVATE TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_comm_pingpong comm_pingpong.cpp)
target_link_libraries(bench_comm_pingpong PRIVATE tasknet_comm)

add_executable(bench_executor_latency executor_latency.cpp)
target_link_libraries(bench_executor_latency PRIVATE tasknet_executor tasknet_sim_ode)
target_compile_definitions(bench_executor_latency PRIVATE TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# Needs the tests' browser helper (headless Chromium over the DevTools protocol).
if(TARGET tasknet_test_support)
  add_executable(bench_monitor_latency monitor_latency.cpp)
  target_link_libraries(bench_monitor_latency PRIVATE tasknet_test_support)
  target_compile_definitions(bench_monitor_latency PRIVATE TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                           TASKNET_BINARY="$<TARGET_FILE:tasknet>")
endif()

add_executable(bench_simulate simulate.cpp)
target_link_libraries(bench_simulate PRIVATE tasknet_statistical tasknet_framework)
target_compile_definitions(bench_simulate PRIVATE TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
