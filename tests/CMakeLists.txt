# Test suite: tests/<module>/<thing>_test.cpp, one executable test_<module> (or
# test_<module>_<part> where a module's tests need another label or library).
# Labels: unit, integration, codec, fuzz, qemu, aarch64, browser (headless Chromium).
# Real data: tests read $SG_DATA_DIR (default ../shared/data beside the checkout) and skip with a
# visible message when it is absent.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(sg_test_common INTERFACE)
target_include_directories(sg_test_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_definitions(sg_test_common INTERFACE
  SG_DEFAULT_DATA_DIR="${SG_DEFAULT_DATA_DIR}"
  SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
  SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sg_test_common INTERFACE GTest::gtest GTest::gtest_main GTest::gmock)

# sg_add_gtest(name SOURCES a.cpp ... LIBS lib ... LABELS label [TIMEOUT s]
#              [SUITE_LABELS "gtest-filter" label timeout ...])
# One label per test (gtest_discover_tests splits a list given as a property value). With
# SUITE_LABELS, one executable's tests get their labels from their suite names: each triple
# registers the tests its filter selects (e.g. "Emu*:Cli*" integration 120, "-Emu*:Cli*" unit 60).
function(sg_add_gtest name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;LIBS;LABELS;SUITE_LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE sg_test_common ${T_LIBS})
  sg_warnings(${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Cross builds list the tests under the emulator when ctest runs, not at build time.
  if(CMAKE_CROSSCOMPILING)
    set(_mode DISCOVERY_MODE PRE_TEST)
  endif()
  if(NOT T_SUITE_LABELS)
    set(T_SUITE_LABELS "*" "${T_LABELS}" ${T_TIMEOUT})
  endif()
  list(LENGTH T_SUITE_LABELS _n)
  math(EXPR _last "${_n} - 1")
  foreach(i RANGE 0 ${_last} 3)
    math(EXPR _l "${i} + 1")
    math(EXPR _t "${i} + 2")
    list(GET T_SUITE_LABELS ${i} _filter)
    list(GET T_SUITE_LABELS ${_l} _label)
    list(GET T_SUITE_LABELS ${_t} _timeout)
    gtest_discover_tests(${name} ${_mode} TEST_FILTER "${_filter}"
      DISCOVERY_TIMEOUT 240
      PROPERTIES LABELS "${_label}" TIMEOUT ${_timeout})
  endforeach()
endfunction()

file(GLOB _dirs LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _dirs)
set(SG_TEST_DIRS "all" CACHE STRING "Test folders to build (all, or a ;-list)")
foreach(d IN LISTS _dirs)
  if(NOT SG_TEST_DIRS STREQUAL "all" AND NOT d IN_LIST SG_TEST_DIRS)
    continue()
  endif()
  if(NOT d STREQUAL "common" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
