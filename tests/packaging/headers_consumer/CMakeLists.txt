# A consumer of femdem's header-only part: find_package(... COMPONENTS headers) must not need
# CGAL or toml++, and femdem::headers must link what it promises (kernels, materials).
cmake_minimum_required(VERSION 3.21)
project(femdem_headers_consumer LANGUAGES CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
find_package(femdem 0.1 CONFIG REQUIRED COMPONENTS headers)
if(TARGET CGAL::CGAL OR TARGET tomlplusplus::tomlplusplus)
  message(FATAL_ERROR "femdem's headers component looked for CGAL or toml++")
endif()
add_executable(headers_consumer main.cpp)
target_link_libraries(headers_consumer PRIVATE femdem::headers)
