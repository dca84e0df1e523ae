# The three programs: thin main() files over the libraries, built side by side into bin/ (a
# launch finds tasknet-robot and tasknet-sim beside tasknet).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_executable(tasknet tasknet/main.cpp)
target_link_libraries(tasknet PRIVATE tasknet_cli)

add_executable(tasknet-robot tasknet-robot/main.cpp)
target_link_libraries(tasknet-robot PRIVATE tasknet_robot)

add_executable(tasknet-sim tasknet-sim/main.cpp)
target_link_libraries(tasknet-sim PRIVATE tasknet_sim_ode)
