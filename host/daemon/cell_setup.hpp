// Everything a CellDaemon needs, loaded from a cell config: calibration, hand-eye, workpiece
// model, arm file, and the camera (the built-in backends plus `sim`, which renders the demo cell
// of demo_cell.hpp with the config's calibration and hand-eye, scene seed = camera.seed).
#pragma once

#include <string>

#include "daemon/cell_config.hpp"
#include "daemon/cell_daemon.hpp"

namespace sg::daemon {

// Throws std::runtime_error with one line naming the file at fault. The camera is not opened
// here (CellDeps::open_camera does it on the capture thread).
CellDeps load_cell(const CellConfig& config, const std::string& link_port);

}  // namespace sg::daemon
