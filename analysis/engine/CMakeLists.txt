# The GSPN engine: nets and their readers and writers, state space, CTMC, solvers, measures,
# queries, invariants, the firing rule, export. Knows nothing of robots or plans.
add_library(tasknet_analysis
  src/file_io.cpp
  src/label.cpp
  src/net.cpp
  src/yaml_input.cpp
  src/yaml_net.cpp
  src/pnml.cpp
  src/invariants.cpp
  src/state_space.cpp
  src/symmetry.cpp
  src/graph.cpp
  src/sparse.cpp
  src/ctmc.cpp
  src/solvers.cpp
  src/measures.cpp
  src/queries.cpp
  src/qualitative.cpp
  src/export.cpp
  src/analyse.cpp
  src/firing.cpp
  src/mdp.cpp
)
target_include_directories(tasknet_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_analysis
  PUBLIC tasknet_core yaml-cpp nlohmann_json::nlohmann_json
  PRIVATE pugixml::pugixml Eigen3::Eigen tasknet_suitesparse)
