cmake_minimum_required(VERSION 3.22)
project(hybridloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HYBRIDLOC_BUILD_TESTS "Build the CppUTest suites" ON)
option(HYBRIDLOC_BUILD_HOST "Build host_sim and tools (host programs)" ON)
# host_sim's library alone (the sim board of hybridloc-fw), e.g. for the aarch64 build whose firmware
# is checked under qemu with simulated devices. On whenever HYBRIDLOC_BUILD_HOST is.
option(HYBRIDLOC_BUILD_SIM "Build host_sim's library (the firmware's sim board)" OFF)
option(HYBRIDLOC_BUILD_FUZZERS "Build the libFuzzer targets (clang only; scripts/fuzz.sh)" OFF)
option(HYBRIDLOC_EIGEN_CHECKS "Route Eigen asserts to a hook; enables EIGEN_RUNTIME_NO_MALLOC checks" OFF)

include(cmake/warnings.cmake)
include(cmake/version.cmake)

# ccache, when installed, speeds up rebuilds (and builds of other worktrees with CCACHE_BASEDIR set).
find_program(HYBRIDLOC_CCACHE ccache)
if(HYBRIDLOC_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HYBRIDLOC_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Real data shared by tests and benchmarks (read in place), and the committed PCA-SIFT eigenspace.
set(HYBRIDLOC_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real data")
set(HYBRIDLOC_PCA_EIGENSPACE_PATH "${PROJECT_SOURCE_DIR}/data/pca_sift/eigenspace.bin")

add_subdirectory(base)
add_subdirectory(algo)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hal/CMakeLists.txt)
  add_subdirectory(hal)
endif()
if(HYBRIDLOC_BUILD_HOST OR HYBRIDLOC_BUILD_SIM)
  # mapping: recordings and the map builder (host code, no simulator); host_sim records into it.
  add_subdirectory(mapping)
  add_subdirectory(host_sim)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt AND TARGET hybridloc_hal_core)
  add_subdirectory(firmware)
endif()
if(HYBRIDLOC_BUILD_HOST)
  add_subdirectory(tools)
endif()
if(HYBRIDLOC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(HYBRIDLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
