add_library(tasknet_comm
  src/dds.cpp
  src/lossy_transport.cpp
  src/faults.cpp
  src/comm_actions.cpp
  src/liveness.cpp
  src/participant_options.cpp
  src/trace_feed.cpp
)
target_include_directories(tasknet_comm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_comm PUBLIC tasknet_idl tasknet_core fastrtps fastcdr Threads::Threads)
add_subdirectory(team_options)
