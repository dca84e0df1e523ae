# The field's settings and predicate names without the physics: what the launcher and lint check
# before a world starts. It reads ODE's headers for their precision but does not link ODE.
add_library(tasknet_field_config src/field_config.cpp)
target_include_directories(tasknet_field_config PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_field_config PRIVATE tasknet_core tasknet_analysis yaml-cpp)
target_compile_definitions(tasknet_field_config PRIVATE TASKNET_ODE_VERSION="${ODE_VERSION}")
