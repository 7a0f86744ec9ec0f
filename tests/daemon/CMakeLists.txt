sg_add_gtest(test_daemon SOURCES daemon_unit_test.cpp cell_config_test.cpp
  LIBS sg_daemon sg_sim_locate LABELS "unit")
sg_add_gtest(test_daemon_cell SOURCES daemon_cell_test.cpp daemon_commands_test.cpp
  LIBS sg_daemon sg_sim_locate LABELS "integration" TIMEOUT 400)
add_dependencies(test_daemon_cell armfw-emu stereograsp)
add_dependencies(test_daemon stereograsp)
