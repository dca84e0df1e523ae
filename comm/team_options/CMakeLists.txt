# The command lines of the team's processes: the options tasknet launch, tasknet-robot and
# tasknet-sim share, each defined once.
add_library(tasknet_team_options src/team_options.cpp)
target_include_directories(tasknet_team_options PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_team_options PUBLIC tasknet_comm tasknet_core PRIVATE CLI11::CLI11)
