# Firmware core tests: the core driven through its real input path (frames in, ticks, frames
# out) with test HALs; no pty, no process. Label: unit.
sg_add_gtest(test_firmware
  SOURCES stale_grasp_test.cpp set_config_test.cpp field_ranges_test.cpp
          heartbeat_timeout_test.cpp rx_overflow_test.cpp
          protocol_model_test.cpp joint_blend_test.cpp
          config_record_test.cpp packet_encode_test.cpp ik_branch_test.cpp
          deferred_check_test.cpp
  LIBS armfw_core
  LABELS unit)
