%YAML:1.0
---
# Unimation PUMA 560, standard D-H (Corke, "Robotics, Vision and Control", mdl_puma560;
# after Armstrong, Khatib & Burdick 1986). Used to validate the kinematics against the
# literature; not a product arm. SI units, angles in radians.
model: "puma560"
convention: "standard"
joints:
  - { a: 0.0,    alpha: 1.5707963267948966,  d: 0.0,     theta_offset: 0.0,
      q_min: -2.792527, q_max: 2.792527, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: 0.0 }
  - { a: 0.4318, alpha: 0.0,                 d: 0.0,     theta_offset: 0.0,
      q_min: -0.785398, q_max: 3.926991, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: 1.570796 }
  - { a: 0.0203, alpha: -1.5707963267948966, d: 0.15005, theta_offset: 0.0,
      q_min: -3.926991, q_max: 0.785398, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: -1.570796 }
  - { a: 0.0,    alpha: 1.5707963267948966,  d: 0.4318,  theta_offset: 0.0,
      q_min: -1.919862, q_max: 2.967060, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0 }
  - { a: 0.0,    alpha: -1.5707963267948966, d: 0.0,     theta_offset: 0.0,
      q_min: -1.745329, q_max: 1.745329, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0 }
  - { a: 0.0,    alpha: 0.0,                 d: 0.0,     theta_offset: 0.0,
      q_min: -4.642576, q_max: 4.642576, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0 }
base: { position: [0.0, 0.0, 0.0], quaternion: [1.0, 0.0, 0.0, 0.0] }
tool: { position: [0.0, 0.0, 0.0], quaternion: [1.0, 0.0, 0.0, 0.0] }
gripper: { open_us: 1000.0, closed_us: 2000.0, time_s: 0.5 }
servo_rate_hz: 50
telemetry_period_ms: 50
heartbeat_timeout_ms: 500
