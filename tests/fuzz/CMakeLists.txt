# libFuzzer targets, one per reader (configure with clang and -DTASKNET_FUZZ=ON; see scripts/fuzz).
foreach(target yaml_net pnml expression)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE tasknet_analysis)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
