sg_host_library(sg_sim
  textures.cpp
  scene_io.cpp
  scene_generator.cpp
  ray_cast.cpp
  renderer.cpp
  chessboard_views.cpp
  calibration_error.cpp
  default_rig.cpp
  sim_stereo_source.cpp)
target_link_libraries(sg_sim PUBLIC sg_calib sg_stereo ${OpenCV_LIBS})
# The textures are found relative to the program (share/stereograsp/textures beside bin/): the
# build tree gets a copy at configure time, `cmake --install` puts them under the prefix.
include(GNUInstallDirs)
file(COPY ${PROJECT_SOURCE_DIR}/tools/assets/textures DESTINATION ${CMAKE_BINARY_DIR}/share/stereograsp)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/tools/assets/textures
        DESTINATION ${CMAKE_INSTALL_DATADIR}/stereograsp)

# The simulator as the test bench of locate: workpiece models from the simulator's own render of
# a part's face, scoring of locate results against a scene's ground truth, the demo cell and the
# `sim` camera backend. Production libraries never link it; the CLI and the tests do.
sg_host_library(sg_sim_locate workpiece_reference.cpp workpiece_photo.cpp locate_score.cpp
  demo_cell.cpp
  sim_camera_backend.cpp)
target_link_libraries(sg_sim_locate PUBLIC sg_sim sg_locate sg_camera PRIVATE sg_geometry)

# What a calibration from generated board views costs against the true rig (docs/calibration.md).
add_executable(sg-calib-accuracy ${PROJECT_SOURCE_DIR}/tools/calib-accuracy/main.cpp)
target_link_libraries(sg-calib-accuracy PRIVATE sg_sim sg_stereo CLI11::CLI11)
sg_warnings(sg-calib-accuracy)

# The generator of the procedural textures in tools/assets/textures (run by hand, output committed).
add_executable(sg-texture-gen ${PROJECT_SOURCE_DIR}/tools/texture-gen/main.cpp)
target_link_libraries(sg-texture-gen PRIVATE ${OpenCV_LIBS} CLI11::CLI11)
sg_warnings(sg-texture-gen)
