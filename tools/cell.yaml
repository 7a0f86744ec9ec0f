%YAML:1.0
---
# StereoGrasp cell configuration: the default installed to <prefix>/etc/stereograsp/cell.yaml.
# Read with OpenCV FileStorage; SI units (m, s). Comments go on lines of their own (FileStorage
# reads a comment after an unquoted value as part of the value). Check the cameras with
#   stereograsp camera grab --config /usr/local/etc/stereograsp/cell.yaml --count 3
# See docs/raspberry-pi.md.

# Cameras (host/camera/camera_config.hpp lists every key).
#   backend: files | v4l2 | libcamera | sim
#   layout:  pair (two CSI cameras) | side_by_side (one stereo module or one USB device)
#   left/right: libcamera id or index from `stereograsp camera list`
#   width/height: per eye; exposure_s, analogue_gain: 0 = automatic
#   max_skew_s: warn when the two sensor timestamps of a pair differ more
camera:
  backend: "libcamera"
  layout: "pair"
  left: "0"
  right: "1"
  width: 640
  height: 480
  fps: 30
  exposure_s: 0
  analogue_gain: 0
  max_skew_s: 0.004

# Files the daemon reads, as installed (calibration, hand-eye and workpiece come from your cell).
arm_file: "/usr/local/share/stereograsp/arms/desktop6.yaml"
calibration: "/var/lib/stereograsp/stereo_calibration.yaml"
handeye: "/var/lib/stereograsp/handeye.yaml"
model: "/var/lib/stereograsp/workpiece.yaml"

# Serial link to the arm controller (docs/hardware.md): the Pi's PL011 UART on GPIO14/15.
link:
  port: "/dev/ttyAMA0"
  baud: 115200
