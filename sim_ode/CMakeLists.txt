add_library(tasknet_sim_ode src/sim.cpp)
target_include_directories(tasknet_sim_ode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_sim_ode PUBLIC tasknet_comm tasknet_analysis)
