# The wire contract: nanopb runtime + generated messages + the portable codec.
# Compiled for the host and for the MCU alike (no heap, no exceptions).
add_library(sg_nanopb STATIC
  ${NANOPB_SRC_DIR}/pb_common.c ${NANOPB_SRC_DIR}/pb_encode.c ${NANOPB_SRC_DIR}/pb_decode.c)
target_include_directories(sg_nanopb SYSTEM PUBLIC ${NANOPB_SRC_DIR})

sg_nanopb_generate(ARMLINK_PB ${CMAKE_CURRENT_SOURCE_DIR}/armlink.proto)
add_library(armlink_proto STATIC ${ARMLINK_PB})
target_include_directories(armlink_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(armlink_proto PUBLIC sg_nanopb)

file(GLOB ARMLINK_CODEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/codec/*.cpp)
add_library(armlink_codec STATIC ${ARMLINK_CODEC_SOURCES})
target_include_directories(armlink_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(armlink_codec PUBLIC armlink_proto)
sg_warnings(armlink_codec)
sg_portable(armlink_codec)
