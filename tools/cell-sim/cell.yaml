%YAML:1.0
---
# The simulated StereoGrasp cell: everything in this folder, nothing outside the repository.
#   build/host/bin/stereograsp run --config tools/cell-sim/cell.yaml --emulator --cycles 1
# The `sim` camera renders the demo cell (host/daemon/demo_cell.hpp): the desktop arm at the
# origin of the table, the stereo rig of stereo_calibration.yaml placed as handeye.yaml says, and
# the workpiece of workpiece.yaml.gz at a random pose chosen by camera.seed.
# The three data files are generated: `stereograsp demo --export-cell tools/cell-sim`.
# Keys and defaults: host/daemon/cell_config.hpp. Comments on lines of their own.
camera:
  backend: "sim"
  width: 640
  height: 480
  fps: 30
  seed: 1

arm_file: "../../firmware/arms/desktop6.yaml"
calibration: "stereo_calibration.yaml"
handeye: "handeye.yaml"
model: "workpiece.yaml.gz"

# Empty port: give --port DEV, or --emulator to start armfw-emu next to stereograsp.
link:
  port: ""
  baud: 115200
  reconnect_max_s: 5

cell:
  stable_frames: 3
  stable_position_m: 0.004
  stable_rotation_deg: 2.0
  lost_frames: 15
  approach_m: 0.05
  retreat_m: 0.04
  speed: 1.0
  grasp_timeout_s: 30
  max_attempts: 3
  cycles: 0

daemon:
  queue_depth: 2
  camera_timeout_s: 2.0
  status_period_s: 1.0
  log: ""
  # 1: the next pair from the part last found: its face aligned where that pose puts it, or
  # searched for around it, also turned (no features), then the features around it, the whole
  # image when lost (locate options track_last_pose, track_search, track_search_max_turn_deg)
  track: 1
  # while tracking, the whole image as well every this many pairs (a part come into view; one
  # whole-image locate costs about 25 tracked pairs); 0: after a miss only
  redetect_every: 150
  # while nothing is found, the plane-view search (far and small parts on the table) on every
  # this many pairs only, the first included; 1: every pair, 0: never
  plane_view_every: 4
