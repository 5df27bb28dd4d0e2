# The coupled FEM/DEM tutorial, built against an installed femdem: configure with
#   cmake -S examples/tutorial_coupled -B build-tutorial -DCMAKE_PREFIX_PATH=<femdem's install prefix>
cmake_minimum_required(VERSION 3.21)
project(femdem_tutorial_coupled LANGUAGES CXX)
# an explicit solver unoptimised is two orders of magnitude slower: Release unless told otherwise
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_package(femdem 0.1 CONFIG REQUIRED)
add_executable(tutorial_coupled main.cpp)
target_link_libraries(tutorial_coupled PRIVATE femdem::femdem)
