sg_host_library(sg_arm arm_yaml.cpp)
target_link_libraries(sg_arm PUBLIC armfw_core ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
