sg_add_bench(bench_station SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_station.cpp LIBS sg_station)
target_include_directories(bench_station PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_compile_definitions(bench_station PRIVATE SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
add_dependencies(bench_station station-emu)
