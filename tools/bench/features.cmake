# Features: our SURF / SURF_FREAK / Hamming matching next to OpenCV's ORB, SIFT, AKAZE, BRISK.
sg_add_bench(bench_features SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_features.cpp LIBS sg_features)
