# Locate (workpiece recognition + stereo + 6-D pose) per stage and in total on a generated
# 640x480 pair: SURF_FREAK next to the same pipeline with OpenCV's ORB and SIFT, 1 and 2 threads.
if(TARGET sg_locate)
  sg_add_bench(bench_locate SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_locate.cpp LIBS sg_sim_locate)
endif()
