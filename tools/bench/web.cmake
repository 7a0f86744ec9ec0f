# Web view: `stereograsp run` on the sim cell, its pipeline rate with 0 and with 20 open viewers
# (MJPEG + events each).
if(TARGET sg_web)
  sg_add_bench(bench_web SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_web.cpp LIBS sg_web PkgConfig::HTTPLIB)
  target_include_directories(bench_web PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
  target_compile_definitions(bench_web PRIVATE SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(bench_web stereograsp armfw-emu)
endif()
