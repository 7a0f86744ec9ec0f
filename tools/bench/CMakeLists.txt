# Benchmarks (Google Benchmark). Each bench_<area>.cpp is its own executable in bin/.
# Results and the commands that produced them are in BENCHMARKS.md.
find_package(benchmark REQUIRED)
function(sg_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${B_LIBS})
  target_compile_definitions(${name} PRIVATE SG_DEFAULT_DATA_DIR="${SG_DEFAULT_DATA_DIR}"
                                             SG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  sg_warnings(${name})
endfunction()
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(b IN LISTS _benches)
  include(${b})
endforeach()
