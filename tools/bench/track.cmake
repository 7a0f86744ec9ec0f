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
