find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl QUIET)
sg_add_gtest(test_kinematics
  SOURCES ik_roundtrip_test.cpp ik_singular_test.cpp ik_float_test.cpp classify_test.cpp
          arm_yaml_test.cpp
  LIBS sg_arm armfw_core Eigen3::Eigen
  LABELS unit)
if(orocos_kdl_FOUND)
  sg_add_gtest(test_kinematics_kdl SOURCES fk_kdl_test.cpp
    LIBS sg_arm armfw_core ${orocos_kdl_LIBRARIES} LABELS unit)
  target_include_directories(test_kinematics_kdl SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
else()
  message(WARNING "orocos_kdl not found: the FK cross-check against KDL is not built")
endif()
find_package(nlohmann_json 3.10 REQUIRED)
sg_add_gtest(test_kinematics_cli SOURCES cli_test.cpp LIBS nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(test_kinematics_cli stereograsp)
