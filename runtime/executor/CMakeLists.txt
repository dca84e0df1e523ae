add_library(tasknet_executor src/executor.cpp src/trace.cpp src/collector.cpp)
target_include_directories(tasknet_executor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_executor PUBLIC tasknet_framework tasknet_comm
                                       PRIVATE nlohmann_json::nlohmann_json)
