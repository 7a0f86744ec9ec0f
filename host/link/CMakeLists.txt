sg_host_library(sg_link serial_transport.cpp arm_client.cpp)
target_link_libraries(sg_link PUBLIC armfw_core armlink_codec PkgConfig::SERIALPORT Threads::Threads)
