# The real firmware binary (stm32f4 preset) under qemu-system-arm -M netduinoplus2. Label: qemu.
# The ELF comes from the MCU build; tests skip with a visible message when it is absent.
set(SG_FIRMWARE_ELF "${PROJECT_SOURCE_DIR}/build/stm32f4/firmware/armfw.elf" CACHE FILEPATH
    "armfw.elf of the stm32f4 build that the qemu tests run (env SG_FIRMWARE_ELF overrides)")

find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

add_library(sg_qemu_harness STATIC qemu_machine.cpp)
target_include_directories(sg_qemu_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sg_qemu_harness PRIVATE SG_FIRMWARE_ELF_DEFAULT="${SG_FIRMWARE_ELF}")
target_link_libraries(sg_qemu_harness PUBLIC armlink_codec Threads::Threads)
sg_warnings(sg_qemu_harness)

sg_add_gtest(test_qemu_selftest SOURCES selftest_qemu_test.cpp LIBS sg_qemu_harness LABELS qemu)
sg_add_gtest(test_qemu_firmware SOURCES firmware_qemu_test.cpp
  LIBS sg_qemu_harness sg_link nlohmann_json::nlohmann_json LABELS qemu TIMEOUT 120)
add_dependencies(test_qemu_firmware stereograsp)
sg_add_gtest(test_qemu_stored_config SOURCES stored_config_qemu_test.cpp
  LIBS sg_qemu_harness armfw_core LABELS qemu)
sg_add_gtest(test_qemu_fault_report SOURCES fault_report_qemu_test.cpp LIBS sg_qemu_harness sg_link LABELS qemu)
sg_add_gtest(test_qemu_grasp SOURCES grasp_qemu_test.cpp LIBS sg_qemu_harness sg_link LABELS qemu TIMEOUT 120)
