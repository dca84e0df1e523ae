add_library(tasknet_comm src/comm.cpp)
target_include_directories(tasknet_comm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_comm PUBLIC tasknet_idl tasknet_analysis)
