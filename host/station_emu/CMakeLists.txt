# station-emu: a simulated robotic total station on a pseudo-terminal (GeoCOM), with motorised
# axes, angle and EDM noise, a scripted scene and an overview camera rendered by host/sim.
# The instrument model is a library of its own so that tests can check it against its
# specification without a process in between. Not a production dependency (uses host/sim).
if(NOT TARGET sg_sim OR NOT TARGET sg_station)
  message(STATUS "station-emu: skipped (needs the sim and station host modules)")
  return()
endif()
add_library(sg_station_emu STATIC
  axis.cpp
  edm_model.cpp
  emu_config.cpp
  emu_scene.cpp
  instrument.cpp
  emu_renderer.cpp
  overview_camera.cpp
  camera_server.cpp)
target_include_directories(sg_station_emu PUBLIC ${PROJECT_SOURCE_DIR}/host
                                                 ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(sg_station_emu PUBLIC cxx_std_20)
target_link_libraries(sg_station_emu PUBLIC sg_station sg_sim Threads::Threads)
sg_warnings(sg_station_emu)

# The pty and the UART pacing are armfw-emu's (firmware/emu), reused as they are.
add_executable(station-emu main.cpp ${PROJECT_SOURCE_DIR}/firmware/emu/serial_port.cpp)
target_include_directories(station-emu PRIVATE ${PROJECT_SOURCE_DIR}/firmware/emu)
target_link_libraries(station-emu PRIVATE sg_station_emu CLI11::CLI11)
sg_warnings(station-emu)
install(TARGETS station-emu RUNTIME DESTINATION bin)
