add_library(tasknet_robot src/robot_process.cpp)
target_include_directories(tasknet_robot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_robot PUBLIC tasknet_executor tasknet_team_options
                                    PRIVATE CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
target_compile_definitions(tasknet_robot PRIVATE TASKNET_VERSION="${PROJECT_VERSION}")
