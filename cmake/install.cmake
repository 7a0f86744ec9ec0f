# `cmake --install` layout (FHS, GNUInstallDirs; default prefix /usr/local):
#   bin/stereograsp, bin/armfw-emu, bin/station-emu (install(TARGETS) beside each target)
#   etc/stereograsp/cell.yaml                       default cell configuration (tools/cell.yaml)
#   share/stereograsp/arms/*.yaml                   arm files (firmware/arms/)
#   share/stereograsp/tools/flash                   flashing the arm controller (tools/flash)
#   share/stereograsp/firmware/armfw.{bin,elf,hex}  when an stm32f4 build exists (SG_FIRMWARE_DIR)
#   lib/systemd/system/stereograsp.service          the daemon as a systemd service
#   share/doc/stereograsp/                          README, protocol, GeoCOM, hardware, Raspberry Pi
# With prefix /usr the configuration goes to /etc/stereograsp (GNUInstallDirs' rule for /usr).
if(SG_MCU)
  return()  # the firmware build installs nothing; tools/flash writes its image
endif()
include(GNUInstallDirs)

set(SG_FIRMWARE_DIR "${PROJECT_SOURCE_DIR}/build/stm32f4/firmware" CACHE PATH
    "stm32f4 build output whose armfw images `cmake --install` copies when present")

file(GLOB _sg_arm_files ${PROJECT_SOURCE_DIR}/firmware/arms/*.yaml)
install(FILES ${_sg_arm_files} DESTINATION ${CMAKE_INSTALL_DATADIR}/stereograsp/arms)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/flash DESTINATION ${CMAKE_INSTALL_DATADIR}/stereograsp/tools)
install(FILES ${SG_FIRMWARE_DIR}/armfw.bin ${SG_FIRMWARE_DIR}/armfw.elf ${SG_FIRMWARE_DIR}/armfw.hex
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stereograsp/firmware OPTIONAL)

# The unit and the default configuration name /usr/local paths; they are rewritten for the
# prefix given at install time (cmake --install --prefix) by cmake/install_prefixed.cmake.
install(CODE "
  set(SG_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
  set(SG_INSTALL_WORK \"${CMAKE_BINARY_DIR}/install\")
  set(SG_BINDIR \"${CMAKE_INSTALL_BINDIR}\")
  set(SG_SYSCONFDIR \"${CMAKE_INSTALL_SYSCONFDIR}\")
  set(SG_DATADIR \"${CMAKE_INSTALL_DATADIR}\")
  include(\"${CMAKE_CURRENT_LIST_DIR}/install_prefixed.cmake\")
")

set(_sg_docs ${PROJECT_SOURCE_DIR}/README.md)
foreach(d hardware.md raspberry-pi.md protocol.md geocom.md)
  if(EXISTS ${PROJECT_SOURCE_DIR}/docs/${d})
    list(APPEND _sg_docs ${PROJECT_SOURCE_DIR}/docs/${d})
  endif()
endforeach()
install(FILES ${_sg_docs} DESTINATION ${CMAKE_INSTALL_DOCDIR})
