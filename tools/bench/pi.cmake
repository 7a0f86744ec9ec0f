# Raspberry Pi estimate: the feature stage of a locate on one pair, for callgrind (tools/pi-instructions).
if(TARGET sg_features)
  add_executable(sg-pi-workload ${CMAKE_CURRENT_SOURCE_DIR}/pi_workload.cpp)
  target_link_libraries(sg-pi-workload PRIVATE sg_features)
  target_link_options(sg-pi-workload PRIVATE -Wl,--as-needed)
  sg_warnings(sg-pi-workload)
endif()
# The whole locate of the realistic case (tools/bench/realistic_scene.hpp), for callgrind.
if(TARGET sg_sim_locate)
  add_executable(sg-locate-pi-workload ${CMAKE_CURRENT_SOURCE_DIR}/locate_pi_workload.cpp)
  target_link_libraries(sg-locate-pi-workload PRIVATE sg_sim_locate)
  target_link_options(sg-locate-pi-workload PRIVATE -Wl,--as-needed)
  sg_warnings(sg-locate-pi-workload)
endif()
