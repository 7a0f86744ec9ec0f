%YAML:1.0
# station-emu scene: the IATS paper's kinematic experiment in small. A textured target on a
# 4 m rail across the line of sight, 10 m from a TS16, pushed by hand: waits, accelerates,
# stops half-way, goes on, comes back. Keys and defaults: host/station_emu/emu_config.hpp,
# docs/geocom.md.
#   station-emu --scene host/station_emu/rail_scene.yaml --camera-socket /tmp/station-cam.sock
instrument: { name: "TS16", serial: 3012345, release: 7, version: 20, subversion: 1 }
start: { hz: 6.0864, v: 1.7135 }
motors: { max_speed: 3.1416, max_accel: 6.2832 }
edm: { static_mm: 1.0, static_ppm: 1.5, tracking_mm: 3.0, tracking_ppm: 1.5,
       min_range: 1.0, max_range: 500.0, angle_mgon: 0.3 }
camera: { width: 640, height: 480, fov_h_deg: 15.5, fov_v_deg: 11.7, offset: [ 0.0, -0.045, 0.0 ] }
ground_z: -1.6
rail: { start: [ 10.0, -2.0, -1.45 ], end: [ 10.0, 2.0, -1.45 ] }
target: { size: [ 0.5, 0.5, 0.02 ], texture: "baboon", texel_m: 0.0013 }
# time (s), distance along the rail (m): 0.25 m/s, a 2 s stop, 0.5 m/s, back at 0.4 m/s
script: [ 0.0, 0.0,   2.0, 0.0,   6.0, 1.0,   8.0, 1.0,   12.0, 3.0,   13.0, 3.0,   20.5, 0.0 ]
loop: 1
