# The vocabulary every component shares: the one diagnostic type and exit statuses, what every
# program does with signals and with what its body throws, number
# parsing, and the communication model's rates (the one conversion to an injector's loss and
# delay). No dependency beyond the standard library, so that tasknet_comm links nothing of the
# analysis.
add_library(tasknet_core
  src/diagnostic.cpp
  src/text.cpp
  src/communication.cpp
  src/program.cpp
)
target_include_directories(tasknet_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
