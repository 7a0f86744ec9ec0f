# armfw-emu: the firmware core on the host; serial on a pseudo-terminal, simulated servos.
file(GLOB ARMFW_EMU_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(ARMFW_EMU_SOURCES)
  add_executable(armfw-emu ${ARMFW_EMU_SOURCES})
  target_link_libraries(armfw-emu PRIVATE armfw_core)
  sg_warnings(armfw-emu)
  install(TARGETS armfw-emu RUNTIME DESTINATION bin)
endif()
