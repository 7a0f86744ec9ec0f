# `stereograsp`: one command, one file per subcommand (cmd_*.cpp registers itself).
file(GLOB SG_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(stereograsp ${SG_CLI_SOURCES})
get_property(_libs GLOBAL PROPERTY SG_HOST_LIBS)
target_link_libraries(stereograsp PRIVATE ${_libs} CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(stereograsp PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
sg_warnings(stereograsp)
target_compile_definitions(stereograsp PRIVATE SG_VERSION="${PROJECT_VERSION}")
install(TARGETS stereograsp RUNTIME DESTINATION bin)
