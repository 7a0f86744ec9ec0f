# The web view: the server in-process (unit), against `stereograsp run` with the sim camera and
# armfw-emu (integration), and in headless Chromium (browser; skipped where Chromium is absent).
# PkgConfig::HTTPLIB is the global target host/web finds.
sg_add_gtest(test_web
  SOURCES web_unit_test.cpp web_http_test.cpp web_browser_test.cpp
  LIBS sg_web PkgConfig::HTTPLIB
  SUITE_LABELS "WebUnit*" unit 60 "WebHttp*" integration 300 "WebBrowser*" browser 300)
add_dependencies(test_web stereograsp armfw-emu)
