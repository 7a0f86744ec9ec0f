# The host vision library, one static library per module, and the `stereograsp` command.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d flann highgui videoio aruco video)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)

# sg_host_library(name sources...): a module library, registered for the CLI to link.
function(sg_host_library name)
  add_library(${name} STATIC ${ARGN})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/host)
  target_compile_features(${name} PUBLIC cxx_std_20)
  sg_warnings(${name})
  set_property(GLOBAL APPEND PROPERTY SG_HOST_LIBS ${name})
endfunction()

# Modules (each folder has its own CMakeLists.txt); the CLI comes last and links them all.
file(GLOB _mods LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT _mods)
# SG_HOST_MODULES restricts the build to some modules (e.g. "link;arm") while others are in flux.
set(SG_HOST_MODULES "all" CACHE STRING "Host modules to build (all, or a ;-list)")
foreach(m IN LISTS _mods)
  if(NOT SG_HOST_MODULES STREQUAL "all" AND NOT m IN_LIST SG_HOST_MODULES)
    continue()
  endif()
  if(NOT m STREQUAL "cli" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
add_subdirectory(cli)
