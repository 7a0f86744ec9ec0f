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
