sg_add_bench(bench_link SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_link.cpp LIBS sg_link)
target_include_directories(bench_link PRIVATE ${PROJECT_SOURCE_DIR}/tests/common)
target_compile_definitions(bench_link PRIVATE SG_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
