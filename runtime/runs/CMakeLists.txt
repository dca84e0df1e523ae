add_library(tasknet_runs src/team_record.cpp src/episodes.cpp src/point_measures.cpp
                         src/statistics.cpp)
target_include_directories(tasknet_runs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_runs PUBLIC tasknet_framework nlohmann_json::nlohmann_json
                                   PRIVATE tasknet_statistical tasknet_comm)
