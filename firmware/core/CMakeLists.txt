# armfw core: pure logic shared by the MCU binary, the emulator and the host (fk/ik/plan).
# No registers, no heap, no exceptions, no RTTI.
file(GLOB_RECURSE ARMFW_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(armfw_core STATIC ${ARMFW_CORE_SOURCES})
target_include_directories(armfw_core PUBLIC ${PROJECT_SOURCE_DIR}/firmware)
target_link_libraries(armfw_core PUBLIC armlink_codec)
target_compile_definitions(armfw_core PUBLIC ARMFW_BUILD_ID="${PROJECT_VERSION}")
sg_warnings(armfw_core)
# The MCU's FPU is single precision: a float silently promoted to double is software
# floating point there (~20x slower). Explicit double() stays allowed (printf arguments).
target_compile_options(armfw_core PRIVATE -Wdouble-promotion)
sg_portable(armfw_core)
