# test_track: the taught target, detection on real photos (Oxford graf/boat with their
# ground-truth homographies), tracking a generated sequence, pixels to angles and the camera
# calibration, track-eval, the CLI and the closed loop against station-emu.
# One executable; the labels come from the suite names:
#   Emu*, Cli*   integration (a process or a pseudo-terminal)
#   everything else  unit
if(NOT TARGET sg_track)
  return()
endif()
find_package(nlohmann_json 3.10 REQUIRED)
sg_add_gtest(test_track
  SOURCES
  target_test.cpp
  detect_test.cpp
  opencv_samples_test.cpp
  tracker_test.cpp
  pixel_angles_test.cpp
  calibration_test.cpp
  pointing_controller_test.cpp
  range_reduction_test.cpp
  track_eval_test.cpp
  cli_test.cpp
  emu_test.cpp
  emu_accuracy_test.cpp
  LIBS sg_track nlohmann_json::nlohmann_json
  SUITE_LABELS "-Emu*:Cli*" unit 120
               "Emu*:Cli*" integration 120)
# The station tests' fixture: station-emu on a pty, the CLI runner.
target_include_directories(test_track PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../station)
if(TARGET sg_station_emu)
  target_link_libraries(test_track PRIVATE sg_station_emu)
endif()
if(TARGET station-emu)
  add_dependencies(test_track station-emu)
endif()
add_dependencies(test_track stereograsp)
