# `cmake --install` of this build into a temporary prefix: the layout cmake/install.cmake promises.
sg_add_gtest(install_layout_test SOURCES install_layout_test.cpp LIBS sg_camera LABELS unit)
target_compile_definitions(install_layout_test PRIVATE SG_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                       SG_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(install_layout_test stereograsp)
if(TARGET armfw-emu)
  add_dependencies(install_layout_test armfw-emu)
endif()
