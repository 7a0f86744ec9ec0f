# The aarch64 subset (label `aarch64`), run in CI under qemu-user by the `aarch64` preset:
# the wire codec, the kinematics, the camera pairing and no-camera error, the host link against
# the emulator, and the feature code on one small image compared with the x86 build (NEON test).
# OpenCV code runs ~36x slower under qemu-user, so every case is a short --gtest_filter of an
# existing test executable. The native build gets only the feature dump (the x86 reference).

if(TARGET sg_features)
  add_executable(sg-features-dump features_dump.cpp)
  target_link_libraries(sg-features-dump PRIVATE sg_features)
  sg_warnings(sg-features-dump)
endif()

if(NOT CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "aarch64")
  return()
endif()

# Not through sg_add_gtest: it runs only as the fixture-bound case below.
if(TARGET sg_features)
  add_executable(test_aarch64_neon neon_features_test.cpp)
  target_link_libraries(test_aarch64_neon PRIVATE sg_test_common sg_features)
  sg_warnings(test_aarch64_neon)
endif()

# The native (x86) build whose sg-features-dump gives the reference; tools/test builds it first.
set(SG_NATIVE_BUILD_DIR "${PROJECT_SOURCE_DIR}/build/host" CACHE PATH
    "native build directory whose bin/sg-features-dump is the NEON test's reference")
set(SG_AARCH64_DIR "${CMAKE_CURRENT_SOURCE_DIR}" CACHE INTERNAL "tests/aarch64 (for the deferred registration)")

# Children that tests start (armfw-emu, ...) are aarch64 too; without binfmt the kernel cannot
# run them, so those tests get SG_BIN_DIR pointing at small wrappers that call the emulator.
list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " _sg_emu)
foreach(exe armfw-emu stereograsp sg-fault-relay)
  file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/qemu-bin/${exe}
       CONTENT "#!/bin/sh\nexec ${_sg_emu} \"$<TARGET_FILE:${exe}>\" \"$@\"\n"
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE
       CONDITION $<TARGET_EXISTS:${exe}>)
endforeach()

# sg_aarch64_case(name TARGET exe FILTER gtest-filter [ENVIRONMENT k=v ...]): one emulated case.
function(sg_aarch64_case name)
  cmake_parse_arguments(C "" "TARGET;FILTER" "ENVIRONMENT" ${ARGN})
  if(NOT TARGET ${C_TARGET})
    message(STATUS "aarch64 subset: ${C_TARGET} does not exist (yet); case ${name} not registered")
    return()
  endif()
  add_test(NAME aarch64.${name} COMMAND ${C_TARGET} --gtest_filter=${C_FILTER} --gtest_brief=1)
  set_tests_properties(aarch64.${name} PROPERTIES LABELS aarch64 TIMEOUT 600
                       ENVIRONMENT "${C_ENVIRONMENT}")
endfunction()

option(SG_AARCH64_SUBSET_ONLY
       "cross build: of the test executables, build by default only those the aarch64 subset runs" ON)
set(SG_AARCH64_NEEDED test_proto test_kinematics test_camera test_link sg-fault-relay test_aarch64_neon
    CACHE INTERNAL "test executables the aarch64 subset runs")

# Every other test executable leaves the default build (ctest reports it as <name>_NOT_BUILT,
# outside the label); `cmake --build build/aarch64 --target <name>` still builds it.
function(sg_aarch64_trim dir)
  get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d IN LISTS _subdirs)
    sg_aarch64_trim(${d})
  endforeach()
  get_property(_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t IN LISTS _targets)
    get_target_property(_type ${t} TYPE)
    if(_type STREQUAL "EXECUTABLE" AND NOT t IN_LIST SG_AARCH64_NEEDED)
      set_target_properties(${t} PROPERTIES EXCLUDE_FROM_ALL ON)
    endif()
  endforeach()
endfunction()

# Registered at the end of the top-level directory, once every test directory has its targets.
function(sg_aarch64_register)
  if(SG_AARCH64_SUBSET_ONLY)
    sg_aarch64_trim(${PROJECT_SOURCE_DIR}/tests)
  endif()
  sg_aarch64_case(codec TARGET test_proto FILTER "Crc32c.*:Cobs.*:Packet.*:McuSession.*:HostWindow.*")
  sg_aarch64_case(kinematics TARGET test_kinematics
                  FILTER "IkSingular.*:Classify.*:ArmYaml.*")
  sg_aarch64_case(camera TARGET test_camera
                  FILTER "CameraConfig.*:FramePairer.*:LibcameraSelection.*:LibcameraSource.*:FilesSource.FolderOfPairsInNameOrder")
  sg_aarch64_case(link_emu TARGET test_link
                  FILTER "LinkEmu.HandshakeReportsTheController:LinkEmu.JointMoveWithLiveTelemetry"
                  ENVIRONMENT "SG_BIN_DIR=${CMAKE_BINARY_DIR}/qemu-bin")
  if(TARGET test_link AND TARGET armfw-emu)
    add_dependencies(test_link armfw-emu)
  endif()

  # NEON: the same image through the aarch64 feature code (under qemu) and the native build.
  if(NOT TARGET test_aarch64_neon)
    message(STATUS "aarch64 subset: no sg_features (yet); NEON case not registered")
    return()
  endif()
  set(_ref ${CMAKE_BINARY_DIR}/neon/features_x86.yml)
  add_test(NAME aarch64.features_reference_native
           COMMAND ${CMAKE_COMMAND} -DDUMP=${SG_NATIVE_BUILD_DIR}/bin/sg-features-dump -DOUT=${_ref}
                   -DIMAGE=middlebury/tsukuba/im2.png -P ${SG_AARCH64_DIR}/native_reference.cmake)
  set_tests_properties(aarch64.features_reference_native PROPERTIES LABELS aarch64 FIXTURES_SETUP neon_ref)
  add_test(NAME aarch64.neon_features COMMAND test_aarch64_neon --gtest_brief=1)
  set_tests_properties(aarch64.neon_features PROPERTIES LABELS aarch64 TIMEOUT 600 FIXTURES_REQUIRED neon_ref
                       ENVIRONMENT "SG_NEON_REFERENCE=${_ref};SG_NEON_IMAGE=middlebury/tsukuba/im2.png")
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL sg_aarch64_register)
