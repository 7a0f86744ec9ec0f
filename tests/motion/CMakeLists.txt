sg_add_gtest(test_motion SOURCES scurve_test.cpp LIBS armfw_core LABELS unit)
