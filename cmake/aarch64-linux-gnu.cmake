# Cross toolchain for the host daemon on a Raspberry Pi 4/5-class board: Debian 12 arm64,
# Cortex-A72 code (runs on the A72 of the Pi 4 and the A76 of the Pi 5).
#
# Links against the private arm64 sysroot built by tools/sysroot-aarch64
# ($SG_AARCH64_SYSROOT, default .deps/sysroot-aarch64 beside the sources). Test executables run
# under qemu-user (no binfmt needed): qemu-aarch64 -cpu cortex-a72 -L <sysroot>.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

if(DEFINED ENV{SG_AARCH64_SYSROOT} AND NOT "$ENV{SG_AARCH64_SYSROOT}" STREQUAL "")
  set(_sg_sysroot "$ENV{SG_AARCH64_SYSROOT}")
else()
  get_filename_component(_sg_sysroot "${CMAKE_CURRENT_LIST_DIR}/../.deps/sysroot-aarch64" ABSOLUTE)
endif()
set(SG_AARCH64_SYSROOT "${_sg_sysroot}" CACHE PATH "arm64 sysroot (tools/sysroot-aarch64)")
if(NOT EXISTS "${SG_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/libc.so.6")
  message(FATAL_ERROR "no arm64 sysroot at ${SG_AARCH64_SYSROOT}: run tools/sysroot-aarch64 "
                      "(or tools/setup --aarch64), or set SG_AARCH64_SYSROOT")
endif()

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT "${SG_AARCH64_SYSROOT}")

set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a72")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a72")
# Shared libraries pull in their own dependencies; let the linker find those inside the sysroot.
set(_sg_rpl "-Wl,-rpath-link,${SG_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu")
string(APPEND _sg_rpl " -Wl,-rpath-link,${SG_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/blas")
string(APPEND _sg_rpl " -Wl,-rpath-link,${SG_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/lapack")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${_sg_rpl}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "${_sg_rpl}")

set(CMAKE_FIND_ROOT_PATH "${SG_AARCH64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(ENV{PKG_CONFIG_DIR} "")
set(ENV{PKG_CONFIG_LIBDIR} "${SG_AARCH64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${SG_AARCH64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${SG_AARCH64_SYSROOT}")

# Test binaries (and gtest discovery) run under user-mode emulation on the build machine.
find_program(SG_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR "${SG_QEMU_AARCH64};-cpu;cortex-a72;-L;${SG_AARCH64_SYSROOT}")
