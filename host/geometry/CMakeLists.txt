# sg_geometry: the rotation conventions every module shares (angles, quaternions), on Eigen.
sg_host_library(sg_geometry rotation.cpp)
target_link_libraries(sg_geometry PUBLIC ${OpenCV_LIBS} PRIVATE Eigen3::Eigen)
