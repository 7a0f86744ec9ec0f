# Stereo: rectify + epipolar filter + ZNCC region matching of 500 matches vs StereoSGBM (same pair).
sg_add_bench(bench_stereo SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_stereo.cpp LIBS sg_stereo sg_sim sg_calib)
