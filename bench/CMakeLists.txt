# Benchmarks: built by default, run by hand (bench/README.md). They are not tests.
add_executable(bench_kanban kanban.cpp)
target_link_libraries(bench_kanban PRIVATE tasknet_analysis)
target_compile_definitions(bench_kanban PRIVATE TASKNET_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_executable(bench_comm_pingpong comm_pingpong.cpp)
target_link_libraries(bench_comm_pingpong PRIVATE tasknet_comm)
