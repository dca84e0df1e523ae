# Four libraries, each folder one target, the includes pointing one way:
#   core/        tasknet_core         diagnostics, exit statuses, programs' error ladder, number
#                                     parsing, communication rates (tasknet/core/, namespace tasknet)
#   engine/      tasknet_analysis     the GSPN engine (tasknet/analysis/)
#   statistical/ tasknet_statistical  the engine's questions answered by simulation
#                                     (tasknet/statistical/)
#   framework/   tasknet_framework    the thesis framework on the engine (tasknet/framework/)
# The last three are in the namespace tasknet::analysis.
add_subdirectory(core)
add_subdirectory(engine)
add_subdirectory(statistical)
add_subdirectory(framework)
