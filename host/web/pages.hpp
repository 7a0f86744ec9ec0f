// The web view's pages, embedded in the binary (no file, no network needed): HTML with its
// CSS and JavaScript inline. The pages take their data from /events (Server-Sent Events) and the
// JSON API; docs/web.md lists both.
#pragma once

#include <string>

namespace sg::web {

const std::string& index_html();        // "/": the live view
const std::string& calibration_html();  // "/calibration": the calibration report

}  // namespace sg::web
