# Tracking: the tracker (teach once, then frame after frame) on a generated 640x480 sequence,
# SURF_FREAK next to the same tracker built on OpenCV's ORB and SIFT.
if(TARGET sg_track)
  sg_add_bench(bench_track SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_track.cpp LIBS sg_track)
  target_include_directories(bench_track PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                 ${PROJECT_SOURCE_DIR}/tests/track)
  target_compile_definitions(bench_track PRIVATE SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  find_package(GTest REQUIRED)  # the sequence generator's header uses gtest's skip macro
  target_link_libraries(bench_track PRIVATE GTest::gtest)
endif()

# The emulated overview camera's render (station-emu), the other half of the demo's loop.
if(TARGET sg_station_emu)
  sg_add_bench(bench_emu_camera SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_emu_camera.cpp
               LIBS sg_station_emu)
endif()

# The Pi 4 estimate of a tracked frame: the tracker's work, for callgrind (BENCHMARKS.md).
if(TARGET sg_track)
  add_executable(sg-track-pi-workload ${CMAKE_CURRENT_LIST_DIR}/track_pi_workload.cpp)
  target_include_directories(sg-track-pi-workload PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
                                                          ${PROJECT_SOURCE_DIR}/tests/track)
  target_compile_definitions(sg-track-pi-workload PRIVATE SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                          SG_DEFAULT_DATA_DIR="${SG_DEFAULT_DATA_DIR}"
                                                          SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  find_package(GTest REQUIRED)  # test_data.hpp's skip macro
  target_link_libraries(sg-track-pi-workload PRIVATE sg_track GTest::gtest)
  target_link_options(sg-track-pi-workload PRIVATE -Wl,--as-needed)
  sg_warnings(sg-track-pi-workload)
endif()
