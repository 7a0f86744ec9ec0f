sg_host_library(sg_sim
  textures.cpp
  scene_io.cpp
  scene_generator.cpp
  ray_cast.cpp
  renderer.cpp
  chessboard_views.cpp
  default_rig.cpp
  sim_stereo_source.cpp)
target_link_libraries(sg_sim PUBLIC sg_calib ${OpenCV_LIBS})
target_compile_definitions(sg_sim PRIVATE
  SG_SIM_TEXTURE_DIR="${PROJECT_SOURCE_DIR}/tools/assets/textures")

# The simulator as the test bench of locate: workpiece models from the simulator's own render of
# a part's face, and scoring of locate results against a scene's ground truth. Production code
# never links it.
sg_host_library(sg_sim_locate workpiece_reference.cpp locate_score.cpp)
target_link_libraries(sg_sim_locate PUBLIC sg_sim sg_locate PRIVATE sg_geometry)
