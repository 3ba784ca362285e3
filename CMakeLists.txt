cmake_minimum_required(VERSION 3.25)
project(dustagg VERSION 0.1.0 LANGUAGES C CXX  # C: FindHDF5 probes with the C compiler
        DESCRIPTION "Collisions of adhesive dust aggregates (JKR contacts, rolling, sliding, twisting)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DUSTAGG_BUILD_TESTS "Build the GoogleTest suites" ON)
option(DUSTAGG_BUILD_BENCH "Build the benchmarks" ON)

# Kokkos: Debian's 3.4.1 by default, or the user's 4.x through -DKokkos_ROOT=...
include(backends/kokkos/kokkos.cmake)
# The instruction set of the host code (DUSTAGG_CPU: auto, generic, x86-64-v3, native).
include(backends/cpu_target.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PNG REQUIRED)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)

add_subdirectory(core)
add_subdirectory(kernels)
add_subdirectory(backends)
add_subdirectory(apps)

if(DUSTAGG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(DUSTAGG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
