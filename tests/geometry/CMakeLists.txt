sg_add_gtest(test_geometry SOURCES rotation_test.cpp LIBS sg_geometry LABELS unit)
