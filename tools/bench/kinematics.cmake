# Arm kinematics and motion: closed-form IK vs KDL's numerical LMA solver, trajectory planning.
find_package(orocos_kdl QUIET)
if(orocos_kdl_FOUND AND TARGET sg_arm)
  sg_add_bench(bench_kinematics SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_kinematics.cpp
    LIBS sg_arm armfw_core ${orocos_kdl_LIBRARIES})
  target_include_directories(bench_kinematics SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
endif()
