if(TARGET sg_plant)
  sg_add_bench(bench_plant SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_plant.cpp LIBS sg_plant)
  target_include_directories(bench_plant PRIVATE ${PROJECT_SOURCE_DIR}/tests/common
    ${PROJECT_SOURCE_DIR}/tests/plant)
endif()
