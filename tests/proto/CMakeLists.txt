sg_add_gtest(test_proto SOURCES codec_test.cpp session_test.cpp LIBS armlink_codec LABELS codec)
sg_add_gtest(test_proto_fuzz SOURCES decoder_fuzz_test.cpp LIBS armfw_core LABELS "fuzz" TIMEOUT 600)
