# test_station: the GeoCOM client, the polar geometry, the station emulator's instrument model,
# the client and the CLI against station-emu, and a fuzz target of the reply parser.
# One executable; the labels come from the suite names:
#   Emu*, FakeInstrument*  integration (a pseudo-terminal or a process)
#   Fuzz*                  fuzz
#   everything else        unit
if(NOT TARGET sg_station_emu)
  message(STATUS "test_station: skipped (needs station-emu, i.e. the sim, station, station_emu modules)")
  return()
endif()
add_executable(test_station
  reply_parser_test.cpp
  return_codes_test.cpp
  polar_test.cpp
  instrument_model_test.cpp
  client_emu_test.cpp
  fake_instrument_test.cpp
  camera_test.cpp
  cli_test.cpp
  fuzz_reply_parser_test.cpp)
target_link_libraries(test_station PRIVATE sg_test_common sg_station sg_station_emu)
sg_warnings(test_station)
add_dependencies(test_station station-emu stereograsp)
if(CMAKE_CROSSCOMPILING)
  set(_mode DISCOVERY_MODE PRE_TEST)
endif()
gtest_discover_tests(test_station ${_mode} TEST_FILTER "-Emu*:FakeInstrument*:Fuzz*"
  DISCOVERY_TIMEOUT 240 PROPERTIES LABELS "unit" TIMEOUT 60)
gtest_discover_tests(test_station ${_mode} TEST_FILTER "Emu*:FakeInstrument*"
  DISCOVERY_TIMEOUT 240 PROPERTIES LABELS "integration" TIMEOUT 120)
gtest_discover_tests(test_station ${_mode} TEST_FILTER "Fuzz*"
  DISCOVERY_TIMEOUT 240 PROPERTIES LABELS "fuzz" TIMEOUT 300)
