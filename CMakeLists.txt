cmake_minimum_required(VERSION 3.25)
project(TaskNet VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
# Assertions guard programmer invariants; keep them in every build type we ship.
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
string(REPLACE "-O2" "-O3" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
# Line tables only (-g1): backtraces and debuggers still name file and line, and a translation
# unit compiles in about two thirds of the time of -g (net_commands.cpp 20.8 s against 31.5 s,
# its object 7.2 MiB against 29.6 MiB).
string(REGEX REPLACE "(^| )-g( |$)" "\\1-g1\\2" CMAKE_CXX_FLAGS_RELWITHDEBINFO
       "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
# Release is what scripts/demo builds: optimised without debug information, which compiles in
# about 55 % of the time of RelWithDebInfo (-O2 instead of -O3, no -g); assertions kept.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
set(CMAKE_C_FLAGS_RELEASE "-O2")

option(TASKNET_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TASKNET_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(TASKNET_FUZZ "Build libFuzzer targets for every reader (needs clang)" OFF)
set(TASKNET_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")

add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12 reports false -Wrestrict positives inside libstdc++'s string concatenation at -O3.
add_compile_options($<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(TASKNET_SANITIZE)
  string(REPLACE ";" "," _san "${TASKNET_SANITIZE}")
  add_compile_options(-fsanitize=${_san} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${_san})
endif()
if(TASKNET_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)  # header-only parts: Boost.Math distributions
find_package(PkgConfig REQUIRED)

find_path(SUITESPARSE_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(UMFPACK_LIBRARY umfpack REQUIRED)
find_library(SUITESPARSECONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(tasknet_suitesparse INTERFACE)
target_include_directories(tasknet_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(tasknet_suitesparse INTERFACE ${UMFPACK_LIBRARY} ${SUITESPARSECONFIG_LIBRARY})

add_subdirectory(analysis)
add_subdirectory(idl)
add_subdirectory(comm)
add_subdirectory(sim_ode)
add_subdirectory(runtime)
add_subdirectory(programs)

if(TASKNET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(TASKNET_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
