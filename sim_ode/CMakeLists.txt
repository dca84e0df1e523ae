pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_subdirectory(field_config)

add_library(tasknet_sim_ode
  src/gspn_world.cpp
  src/field.cpp
  src/world_process.cpp
)
target_include_directories(tasknet_sim_ode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_sim_ode PUBLIC tasknet_comm tasknet_team_options tasknet_framework tasknet_field_config
                                      PRIVATE CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::ODE)
target_compile_definitions(tasknet_sim_ode PRIVATE TASKNET_VERSION="${PROJECT_VERSION}")
