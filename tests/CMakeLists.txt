include(GoogleTest)

# Sanitizer builds: libfastrtps 2.9 itself deletes its best-effort RTPS endpoints with a sized
# delete that does not match their allocation (RTPSWriter/RTPSReader destructors, outside our
# code); ASan's check for that is switched off for the processes the tests start, every other
# check stays on.
set(TASKNET_TEST_ENVIRONMENT "")
if(TASKNET_SANITIZE)
  set(TASKNET_TEST_ENVIRONMENT "ASAN_OPTIONS=new_delete_type_mismatch=0")
endif()

add_library(tasknet_test_support STATIC support/process.cpp support/browser.cpp
                                         support/dds_domain.cpp)
target_include_directories(tasknet_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tasknet_test_support PUBLIC tasknet_process nlohmann_json::nlohmann_json)

add_subdirectory(analysis)
add_subdirectory(comm)
add_subdirectory(runtime)
add_subdirectory(sim_ode)
if(TASKNET_FUZZ)
  add_subdirectory(fuzz)
endif()
