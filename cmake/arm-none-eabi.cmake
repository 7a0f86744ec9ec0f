# Cross toolchain for the arm controller: STM32F405/407, Cortex-M4F with single-precision FPU.
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")

set(SG_MCU_FLAGS "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
# No errno from libm: sqrtf becomes one VSQRT.F32 instead of a library call (nothing reads errno).
set(SG_MCU_CODEGEN "-ffunction-sections -fdata-sections -fno-math-errno")
set(CMAKE_C_FLAGS_INIT "${SG_MCU_FLAGS} ${SG_MCU_CODEGEN}")
set(CMAKE_CXX_FLAGS_INIT
    "${SG_MCU_FLAGS} ${SG_MCU_CODEGEN} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${SG_MCU_FLAGS}")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${SG_MCU_FLAGS} -Wl,--gc-sections -nostartfiles --specs=nano.specs")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
