find_package(CLI11 CONFIG REQUIRED)
add_executable(sg-fault-relay fault_relay.cpp)
target_link_libraries(sg-fault-relay PRIVATE CLI11::CLI11)
sg_warnings(sg-fault-relay)

sg_add_gtest(test_link SOURCES link_emu_test.cpp arm_cli_test.cpp watchdog_handshake_test.cpp LIBS sg_link sg_arm LABELS "integration" TIMEOUT 120)
add_dependencies(test_link armfw-emu stereograsp sg-fault-relay)
