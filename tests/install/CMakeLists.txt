# `cmake --install` of this build into a temporary prefix: the layout cmake/install.cmake promises.
sg_add_gtest(test_install SOURCES install_layout_test.cpp LIBS sg_camera LABELS unit)
target_compile_definitions(test_install PRIVATE SG_CMAKE_COMMAND="${CMAKE_COMMAND}"
                                                       SG_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(test_install stereograsp)
if(TARGET armfw-emu)
  add_dependencies(test_install armfw-emu)
endif()
