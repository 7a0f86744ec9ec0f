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
sg_add_gtest(test_station
  SOURCES
  reply_parser_test.cpp
  return_codes_test.cpp
  polar_test.cpp
  instrument_model_test.cpp
  client_emu_test.cpp
  fake_instrument_test.cpp
  camera_test.cpp
  cli_test.cpp
  fuzz_reply_parser_test.cpp
  LIBS sg_station sg_station_emu
  SUITE_LABELS "-Emu*:FakeInstrument*:Fuzz*" unit 60
               "Emu*:FakeInstrument*" integration 120
               "Fuzz*" fuzz 300)
add_dependencies(test_station station-emu stereograsp)
