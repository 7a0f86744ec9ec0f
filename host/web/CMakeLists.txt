# The web view (`stereograsp run --web ADDR:PORT`): live image, state, pose, arm and log in a
# browser, the JSON API, Prometheus metrics (docs/web.md). HTTP is Debian's cpp-httplib.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
sg_host_library(sg_web
  listen_address.cpp
  prometheus_text.cpp
  live_frame.cpp
  calibration_json.cpp
  page_index.cpp
  page_calibration.cpp
  web_server.cpp)
target_link_libraries(sg_web PUBLIC sg_daemon sg_calib nlohmann_json::nlohmann_json
  ${OpenCV_LIBS} Threads::Threads PRIVATE PkgConfig::HTTPLIB)
