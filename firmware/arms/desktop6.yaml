%YAML:1.0
---
# StereoGrasp desktop arm: six 270-degree hobby servos (500-2500 us over 3*pi/2 rad), a
# spherical wrist and a parallel gripper. Standard D-H, SI units, angles in radians.
#   0.10 m base column (d1), 0.15 m upper arm (a2), 0.02 m elbow offset (a3),
#   0.15 m forearm to the wrist centre (d4), 0.05 m wrist centre to flange (d6),
#   TCP 0.06 m beyond the flange between the gripper fingers. Reach ~0.35 m (wrist centre
#   0.30 m from the shoulder + 0.05 m flange).
# At q = 0 the upper arm points straight up (theta_offset2 = pi/2) and the forearm forward.
model: "sg-desktop6"
convention: "standard"
joints:
  - { a: 0.0,  alpha: 1.5707963267948966,  d: 0.10, theta_offset: 0.0,
      q_min: -2.3, q_max: 2.3, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: 0.0,
      direction: 1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
  - { a: 0.15, alpha: 0.0,                 d: 0.0,  theta_offset: 1.5707963267948966,
      q_min: -2.3, q_max: 2.3, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: 0.0,
      direction: 1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
  - { a: 0.02, alpha: 1.5707963267948966,  d: 0.0,  theta_offset: 0.0,
      q_min: -2.3, q_max: 2.3, v_max: 2.0, a_max: 8.0, j_max: 80.0, home: 0.0,
      direction: -1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
  - { a: 0.0,  alpha: -1.5707963267948966, d: 0.15, theta_offset: 0.0,
      q_min: -2.3, q_max: 2.3, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0,
      direction: 1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
  - { a: 0.0,  alpha: 1.5707963267948966,  d: 0.0,  theta_offset: 0.0,
      q_min: -2.3, q_max: 2.3, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0,
      direction: 1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
  - { a: 0.0,  alpha: 0.0,                 d: 0.05, theta_offset: 0.0,
      q_min: -2.3, q_max: 2.3, v_max: 3.0, a_max: 12.0, j_max: 120.0, home: 0.0,
      direction: 1.0, servo_zero: 0.0, servo_center_us: 1500.0, servo_us_per_rad: 424.413,
      servo_min_us: 500.0, servo_max_us: 2500.0 }
base: { position: [0.0, 0.0, 0.0], quaternion: [1.0, 0.0, 0.0, 0.0] }
tool: { position: [0.0, 0.0, 0.06], quaternion: [1.0, 0.0, 0.0, 0.0] }
gripper: { open_us: 1000.0, closed_us: 2000.0, time_s: 0.5 }
servo_rate_hz: 50
telemetry_period_ms: 50
heartbeat_timeout_ms: 500
