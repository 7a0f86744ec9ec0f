sg_add_gtest(test_plant SOURCES plant_unit_test.cpp LIBS sg_plant LABELS "unit")
# A real Mosquitto broker started by the tests (skipped, visibly, where it is not installed).
sg_add_gtest(test_plant_broker SOURCES plant_broker_test.cpp plant_daemon_test.cpp plant_auth_test.cpp
  plant_tls_test.cpp
  LIBS sg_plant sg_daemon sg_sim_locate LABELS "integration" TIMEOUT 300)
target_include_directories(test_plant_broker PRIVATE ${PROJECT_SOURCE_DIR}/tests/daemon)
add_dependencies(test_plant_broker armfw-emu stereograsp)
