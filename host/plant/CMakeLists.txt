# The plant bridge (`stereograsp run --mqtt`, `stereograsp plant status`): the cell's state, poses,
# events and metrics on an MQTT broker, and commands from it (docs/plant.md).
pkg_check_modules(MOSQUITTO REQUIRED IMPORTED_TARGET libmosquitto)
sg_host_library(sg_plant
  broker_address.cpp
  plant_messages.cpp
  outbox.cpp
  mqtt_session.cpp
  plant_bridge.cpp
  plant_status.cpp)
target_link_libraries(sg_plant PUBLIC sg_daemon PkgConfig::MOSQUITTO nlohmann_json::nlohmann_json
  Threads::Threads)
