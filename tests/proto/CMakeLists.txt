sg_add_gtest(test_codec SOURCES test_codec.cpp test_session.cpp LIBS armlink_codec LABELS codec)
sg_add_gtest(test_fuzz_decoder SOURCES fuzz_decoder.cpp LIBS armfw_core LABELS "fuzz" TIMEOUT 600)
