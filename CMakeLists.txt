cmake_minimum_required(VERSION 3.22)
# PCL's CMake config on Debian 12 needs the C language for its VTK/MPI part.
project(octoatlas VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ATLAS_BUILD_TESTS "Build the test executables" ON)
option(ATLAS_BUILD_BENCH "Build the benchmarks under test/bench" ON)
# libFuzzer targets under test/fuzz (clang only); the `fuzz` preset sets the compiler and flags.
option(ATLAS_FUZZ "Build the libFuzzer targets under test/fuzz" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(AtlasWarnings)

find_package(Threads REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(absl REQUIRED)

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(alignment)
add_subdirectory(storage)
add_subdirectory(server)
add_subdirectory(client)

if(ATLAS_BUILD_TESTS OR ATLAS_FUZZ)
  enable_testing()
endif()
if(ATLAS_BUILD_TESTS)
  add_subdirectory(test)
endif()
if(ATLAS_FUZZ)
  add_subdirectory(test/fuzz)
endif()
