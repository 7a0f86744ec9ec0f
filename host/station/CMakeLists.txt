# sg_station: the GeoCOM client for robotic total stations (request/reply logic, return codes,
# typed calls), polar-to-Cartesian geometry and the client of the emulated overview camera.
sg_host_library(sg_station
  return_codes.cpp
  geocom_fields.cpp
  geocom_request.cpp
  geocom_reply.cpp
  line_splitter.cpp
  geocom_client.cpp
  total_station.cpp
  polar.cpp
  station_pose.cpp
  camera_frame.cpp
  camera_client.cpp)
target_link_libraries(sg_station PUBLIC sg_link ${OpenCV_LIBS} Eigen3::Eigen)
