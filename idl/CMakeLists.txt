# DDS types: tasknet.idl compiled by fastddsgen at build time. Nothing generated is committed.
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

set(TASKNET_IDL_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(generated
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknet.cxx
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknet.h
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknetPubSubTypes.cxx
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknetPubSubTypes.h)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${TASKNET_IDL_GENERATED}/tasknet/msg
  COMMAND ${FASTDDSGEN} -replace -d ${TASKNET_IDL_GENERATED}/tasknet/msg ${CMAKE_CURRENT_SOURCE_DIR}/tasknet.idl
          > ${CMAKE_CURRENT_BINARY_DIR}/fastddsgen.log
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tasknet.idl
  COMMENT "fastddsgen tasknet.idl"
  VERBATIM)

add_library(tasknet_idl STATIC
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknet.cxx
  ${TASKNET_IDL_GENERATED}/tasknet/msg/tasknetPubSubTypes.cxx)
target_include_directories(tasknet_idl SYSTEM PUBLIC ${TASKNET_IDL_GENERATED})
target_link_libraries(tasknet_idl PUBLIC fastrtps fastcdr)
# Generated code is not ours to lint.
target_compile_options(tasknet_idl PRIVATE -w)
set_target_properties(tasknet_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
