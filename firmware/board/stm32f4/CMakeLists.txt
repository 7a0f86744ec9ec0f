# armfw for the STM32F405/407 (Cortex-M4F): the portable core + this board.
#   build/stm32f4/firmware/armfw.elf, armfw.bin, armfw.hex       the product
#   build/stm32f4/firmware/armfw-selftest.elf                     board bring-up check (QEMU, semihosting)
set(SG_FLASH_LIMIT 131072 CACHE STRING "Largest allowed firmware flash use, bytes")
set(SG_RAM_LIMIT 49152 CACHE STRING "Largest allowed static RAM use, bytes")
set(ARMFW_LD ${CMAKE_CURRENT_SOURCE_DIR}/stm32f405.ld)

add_library(armfw_board STATIC
  fault_record.cpp clock.cpp systick.cpp usart.cpp pwm.cpp iwdg.cpp config_store.cpp
  board_hal.cpp)
target_include_directories(armfw_board PUBLIC ${PROJECT_SOURCE_DIR}/firmware)
target_link_libraries(armfw_board PUBLIC armfw_core)
sg_warnings(armfw_board)
sg_portable(armfw_board)

# armfw_image(target sources...): an MCU executable with .bin/.hex and the size/heap check.
function(armfw_image target)
  # startup.cpp (vector table, Reset_Handler, fault handlers) and format.cpp (snprintf without
  # heap) are compiled into every image, not taken from an archive, so they always win.
  add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/startup.cpp ${CMAKE_CURRENT_SOURCE_DIR}/format.cpp ${ARGN})
  target_link_libraries(${target} PRIVATE armfw_board)
  target_link_options(${target} PRIVATE -T${ARMFW_LD} -Wl,-Map=$<TARGET_FILE_DIR:${target}>/${target}.map
                      -Wl,--undefined=g_vector_table)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${ARMFW_LD}
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/firmware)
  sg_warnings(${target})
  sg_portable(${target})
  find_program(SG_ARM_NM arm-none-eabi-nm REQUIRED)
  add_custom_command(TARGET ${target} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${target}> $<TARGET_FILE_DIR:${target}>/${target}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${target}> $<TARGET_FILE_DIR:${target}>/${target}.hex
    COMMAND ${CMAKE_COMMAND} -DELF=$<TARGET_FILE:${target}> -DSIZE=${CMAKE_SIZE} -DNM=${SG_ARM_NM}
            -DFLASH_LIMIT=${SG_FLASH_LIMIT} -DRAM_LIMIT=${SG_RAM_LIMIT}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_image.cmake
    VERBATIM)
endfunction()

armfw_image(armfw main.cpp)
armfw_image(armfw-selftest selftest.cpp)
armfw_image(armfw-bench bench_main.cpp)  # tools/mcu-cost runs it under QEMU
