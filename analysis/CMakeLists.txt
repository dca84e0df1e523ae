# Four libraries, each folder one target, the includes pointing one way:
#   core/       tasknet_analysis_core  diagnostics, number parsing, communication rates
#   engine/     tasknet_analysis       the GSPN engine
#   statistical/ tasknet_statistical  the engine's questions answered by simulation
#   framework/  tasknet_framework      the thesis framework on the engine
# Their headers share the include prefix tasknet/analysis/ and the namespace tasknet::analysis.
add_subdirectory(core)
add_subdirectory(engine)
add_subdirectory(statistical)
add_subdirectory(framework)
