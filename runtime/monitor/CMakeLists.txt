add_library(tasknet_monitor
  src/team_view.cpp
  src/predicate_line.cpp
  src/net_drawing.cpp
  src/page.cpp
  src/page_server.cpp
  src/monitor.cpp
)
# Graphviz lays the net out, cpp-httplib serves the page (Debian's packages).
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_include_directories(tasknet_monitor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(tasknet_monitor
  PUBLIC tasknet_comm
  PRIVATE tasknet_runs tasknet_executor tasknet_framework
          nlohmann_json::nlohmann_json PkgConfig::GVC PkgConfig::HTTPLIB)
