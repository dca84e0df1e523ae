# DDS types: the .idl files are compiled by fastddsgen at build time (issue: DDS communication).
add_library(tasknet_idl INTERFACE)
