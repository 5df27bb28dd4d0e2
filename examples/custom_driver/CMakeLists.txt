# A program of your own that links femdem: configure with
#   cmake -S examples/custom_driver -B build-driver -DCMAKE_PREFIX_PATH=<femdem's install prefix>
cmake_minimum_required(VERSION 3.21)
project(femdem_custom_driver LANGUAGES CXX)
# an explicit solver unoptimised is two orders of magnitude slower: Release unless told otherwise
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_package(femdem 0.1 CONFIG REQUIRED)
add_executable(custom_driver main.cpp)
target_link_libraries(custom_driver PRIVATE femdem::femdem)
