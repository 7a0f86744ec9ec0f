# nanopb: the generator comes from Debian's `nanopb` package (/usr/bin/nanopb_generator);
# the runtime C sources come from Debian's *source* package, fetched by tools/setup into
# .deps/nanopb (git-ignored) so that host and MCU compile the very same runtime.
set(SG_NANOPB_VERSION "0.4.7" CACHE STRING "nanopb version the project is pinned to")
set(NANOPB_SRC_DIR "${CMAKE_CURRENT_LIST_DIR}/../.deps/nanopb" CACHE PATH "nanopb runtime sources")

if(NOT EXISTS "${NANOPB_SRC_DIR}/pb_encode.c")
  message(FATAL_ERROR "nanopb runtime sources not found in ${NANOPB_SRC_DIR}: run tools/setup "
                      "(it runs `apt-get source nanopb` into .deps/)")
endif()
file(STRINGS "${NANOPB_SRC_DIR}/pb.h" _pbver REGEX "#define NANOPB_VERSION")
if(NOT _pbver MATCHES "nanopb-${SG_NANOPB_VERSION}")
  message(FATAL_ERROR "nanopb in ${NANOPB_SRC_DIR} is '${_pbver}', expected nanopb-${SG_NANOPB_VERSION}")
endif()

# Debian's generator runs on the system python3 with python3-protobuf (not a virtualenv's).
find_program(NANOPB_GENERATOR NAMES nanopb_generator.py nanopb_generator PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT NANOPB_GENERATOR)
  message(FATAL_ERROR "nanopb_generator.py not found: run tools/setup (Debian package nanopb)")
endif()

# sg_nanopb_generate(OUT_VAR proto_file): generates <name>.pb.c/.pb.h into the binary dir.
function(sg_nanopb_generate out_srcs proto)
  get_filename_component(name ${proto} NAME_WE)
  get_filename_component(dir ${proto} DIRECTORY)
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/${name}.pb.c ${CMAKE_CURRENT_BINARY_DIR}/${name}.pb.h)
  add_custom_command(
    OUTPUT ${gen}
    COMMAND ${NANOPB_GENERATOR} -I ${dir} -D ${CMAKE_CURRENT_BINARY_DIR} ${proto}
    DEPENDS ${proto} ${dir}/${name}.options
    WORKING_DIRECTORY ${dir}
    COMMENT "nanopb: generating ${name}.pb.c")
  set(${out_srcs} ${gen} PARENT_SCOPE)
endfunction()
