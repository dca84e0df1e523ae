# The thesis framework on the engine: model files, templates and expansion into one GSPN
# (Alg. 4.2.1), communication actions, scenarios, plan programs, identification.
add_library(tasknet_framework
  src/net_draft.cpp
  src/model.cpp
  src/expansion.cpp
  src/scenario.cpp
  src/plan.cpp
  src/identification.cpp
  src/identified_models.cpp
  src/departures.cpp
  src/phase_fit.cpp
  src/switch_search.cpp
  src/decisions.cpp
)
target_include_directories(tasknet_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tasknet_framework
  PUBLIC tasknet_analysis
  PRIVATE Boost::headers)
