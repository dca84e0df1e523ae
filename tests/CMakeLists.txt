include(GoogleTest)

add_library(tasknet_test_support STATIC support/process.cpp)
target_include_directories(tasknet_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(analysis)
add_subdirectory(comm)
add_subdirectory(runtime)
add_subdirectory(sim_ode)
if(TASKNET_FUZZ)
  add_subdirectory(fuzz)
endif()
