cmake_minimum_required(VERSION 3.25)
project(stereograsp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 11)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Rebuilds after a small change are cheap with ccache (a Debian package tools/setup installs).
find_program(SG_CCACHE ccache)
if(SG_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${SG_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SG_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(warnings)
include(nanopb)

# The MCU build (arm-none-eabi, no OS) compiles only the portable code and the board.
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  set(SG_MCU ON)
else()
  set(SG_MCU OFF)
endif()

option(SG_BUILD_TESTS "Build the test suite" ON)
option(SG_BUILD_BENCH "Build the benchmarks" ON)

if(NOT SG_MCU)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  # Where the shared real data lives; tests read SG_DATA_DIR at run time and fall back to this.
  set(SG_DEFAULT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH "Default real-data folder")
endif()

add_subdirectory(proto)
add_subdirectory(firmware)

if(NOT SG_MCU)
  add_subdirectory(host)
  if(SG_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
  if(SG_BUILD_BENCH)
    add_subdirectory(tools/bench)
  endif()
endif()
include(install)
