cmake_minimum_required(VERSION 3.21)
project(femdem VERSION 0.1.0
        DESCRIPTION "FEM/DEM coupled and evolved model for the failure of rock and soil"
        LANGUAGES CXX)

option(FEMDEM_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(FEMDEM_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(FEMDEM_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(FEMDEM_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(FEMDEM_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(FEMDEM_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FEMDEM_FUZZ "Build the libFuzzer harnesses of the readers (clang; tools/fuzz.sh runs them)" OFF)

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_EXTENSIONS OFF)
if(FEMDEM_SANITIZE OR FEMDEM_FUZZ)
  # every target, so that a report points at femdem's own code; any undefined behaviour aborts
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
if(FEMDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FEMDEM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(FemdemWarnings)
include(GNUInstallDirs)

# Dependencies: Debian 12 packages only (tools/install-dependencies.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt 9 REQUIRED)
find_package(Threads REQUIRED)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL 5.5 REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
# MPI (mpirun -np N femdem run SCENE) and METIS (the element partition), each used when found
option(FEMDEM_MPI "Build with MPI when it is found (libopenmpi-dev)" ON)
if(FEMDEM_MPI)
  set(MPI_CXX_SKIP_MPICXX TRUE)  # the C interface only (no deprecated C++ bindings)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
find_path(FEMDEM_METIS_INCLUDE_DIR metis.h)
find_library(FEMDEM_METIS_LIBRARY metis)
if(FEMDEM_METIS_INCLUDE_DIR AND FEMDEM_METIS_LIBRARY)
  set(FEMDEM_WITH_METIS ON)
endif()
message(STATUS "femdem: MPI ${MPI_CXX_FOUND}, METIS ${FEMDEM_WITH_METIS}")

# ---- femdem::headers: the header-only core (templates on Dim and on the policies) ----------
add_library(femdem_headers INTERFACE)
add_library(femdem::headers ALIAS femdem_headers)
set_target_properties(femdem_headers PROPERTIES EXPORT_NAME headers)
target_include_directories(femdem_headers INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(femdem_headers INTERFACE cxx_std_20)
# the parallel loops' thread pool (core/thread_pool.hpp) is std::thread: no OpenMP runtime
target_link_libraries(femdem_headers INTERFACE Eigen3::Eigen fmt::fmt Threads::Threads)
if(FEMDEM_NATIVE)
  target_compile_options(femdem_headers INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/femdem/version.hpp @ONLY)

# ---- femdem::femdem: compiled parts (CGAL glue, I/O, explicit instantiations, driver) --------
# CGAL's exact predicates need -frounding-math: keep it (and CGAL's headers) in one object
# library, so that the rest of femdem is optimised normally.
add_library(femdem_cgal_glue OBJECT src/geometry/predicates.cpp)
target_link_libraries(femdem_cgal_glue PRIVATE femdem_headers CGAL::CGAL)
if(BUILD_SHARED_LIBS)
  set_target_properties(femdem_cgal_glue PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
femdem_set_warnings(femdem_cgal_glue)

add_library(femdem
  $<TARGET_OBJECTS:femdem_cgal_glue>
  src/mesh/mesh.cpp
  src/mesh/skin.cpp
  src/mesh/crack.cpp
  src/mesh/generators.cpp
  src/mesh/partition.cpp
  src/core/communicator.cpp
  src/fem/boundary_conditions.cpp
  src/core/eigen_alignment.cpp
  src/io/atomic_file.cpp
  src/io/input_file.cpp
  src/io/gmsh.cpp
  src/io/vtk.cpp
  src/io/history.cpp
  src/io/json.cpp
  src/io/probes.cpp
  src/io/particles_csv.cpp
  src/io/scene.cpp
  src/io/scene_solid.cpp
  src/io/scene_dem.cpp
  src/io/scene_run.cpp
  src/io/configure.cpp
  src/driver/driver.cpp
  src/driver/output_directory.cpp
  src/instantiations/simulator_2d_fem.cpp
  src/instantiations/simulator_2d_contact.cpp
  src/instantiations/simulator_2d_particles.cpp
  src/instantiations/simulator_3d_fem.cpp
  src/instantiations/simulator_3d_contact.cpp
  src/instantiations/simulator_3d_particles.cpp)
add_library(femdem::femdem ALIAS femdem)
set_target_properties(femdem PROPERTIES EXPORT_NAME femdem OUTPUT_NAME femdem
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_link_libraries(femdem PUBLIC femdem_headers PRIVATE $<LINK_ONLY:CGAL::CGAL> tomlplusplus::tomlplusplus)
if(MPI_CXX_FOUND)
  set_source_files_properties(src/core/communicator.cpp PROPERTIES COMPILE_DEFINITIONS FEMDEM_WITH_MPI)
  target_link_libraries(femdem PRIVATE $<LINK_ONLY:MPI::MPI_CXX>)
endif()
if(FEMDEM_WITH_METIS)
  set_source_files_properties(src/mesh/partition.cpp PROPERTIES COMPILE_DEFINITIONS FEMDEM_WITH_METIS)
  if(NOT FEMDEM_METIS_INCLUDE_DIR STREQUAL "/usr/include")  # (-I/usr/include would break the C++ headers)
    set_property(SOURCE src/mesh/partition.cpp APPEND PROPERTY INCLUDE_DIRECTORIES ${FEMDEM_METIS_INCLUDE_DIR})
  endif()
  target_link_libraries(femdem PRIVATE $<LINK_ONLY:${FEMDEM_METIS_LIBRARY}>)
endif()
femdem_set_warnings(femdem)

add_executable(femdem_cli src/driver/main.cpp)
set_target_properties(femdem_cli PROPERTIES OUTPUT_NAME femdem RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(femdem_cli PRIVATE femdem::femdem)
femdem_set_warnings(femdem_cli)

# ---- install and package -------------------------------------------------------------------
install(TARGETS femdem_headers femdem femdem_cli EXPORT femdemTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/femdem DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/femdem/version.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/femdem)
set(FEMDEM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/femdem)
install(EXPORT femdemTargets NAMESPACE femdem:: DESTINATION ${FEMDEM_CMAKE_DIR})
# Eigen's static alignment under this build's flags is part of the binary interface
# (core/eigen_alignment.hpp): recorded in the package, so that a consumer can compare it
file(WRITE ${PROJECT_BINARY_DIR}/eigen_alignment_probe.cpp
  "#include <Eigen/Core>\n#include <cstdio>\nint main() { std::printf(\"%d\", int(EIGEN_MAX_STATIC_ALIGN_BYTES)); }\n")
try_run(femdem_probe_ran femdem_probe_compiled ${PROJECT_BINARY_DIR}/eigen_alignment_probe
  ${PROJECT_BINARY_DIR}/eigen_alignment_probe.cpp LINK_LIBRARIES Eigen3::Eigen
  RUN_OUTPUT_VARIABLE FEMDEM_EIGEN_MAX_STATIC_ALIGN_BYTES)
if(NOT femdem_probe_compiled OR NOT femdem_probe_ran EQUAL 0)
  set(FEMDEM_EIGEN_MAX_STATIC_ALIGN_BYTES unknown)
endif()
message(STATUS "femdem: Eigen's static alignment is ${FEMDEM_EIGEN_MAX_STATIC_ALIGN_BYTES} bytes")
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/femdemConfig.cmake.in ${PROJECT_BINARY_DIR}/femdemConfig.cmake
  INSTALL_DESTINATION ${FEMDEM_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/femdemConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/femdemConfig.cmake ${PROJECT_BINARY_DIR}/femdemConfigVersion.cmake
  DESTINATION ${FEMDEM_CMAKE_DIR})

if(FEMDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FEMDEM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(FEMDEM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# ---- API reference from the headers' comments: `cmake --build build --target femdem_docs`
# (tools/docs.sh installs Doxygen and builds it into build/docs/html)
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_BRIEF "FEM/DEM coupled and evolved model: a C++20 library")
  set(DOXYGEN_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/docs)
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_EXTRACT_ALL YES)
  set(DOXYGEN_STRIP_FROM_PATH ${PROJECT_SOURCE_DIR}/include)
  set(DOXYGEN_STRIP_FROM_INC_PATH ${PROJECT_SOURCE_DIR}/include)
  set(DOXYGEN_EXCLUDE_SYMBOLS "detail;detail::*")
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${PROJECT_SOURCE_DIR}/docs/concepts/README.md)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED NO)
  set(DOXYGEN_QUIET YES)
  set(DOXYGEN_MACRO_EXPANSION YES)  # the out-of-line Simulator members are declared through a macro
  doxygen_add_docs(femdem_docs ${PROJECT_SOURCE_DIR}/include/femdem ${PROJECT_SOURCE_DIR}/docs/concepts
                   COMMENT "femdem: API reference into ${PROJECT_BINARY_DIR}/docs/html")
endif()

if(FEMDEM_BUILD_EXAMPLES)
  # the custom driver is a standalone project (find_package); built here too, so that a change
  # that breaks it fails the build, not only the packaging test
  add_executable(femdem_custom_driver examples/custom_driver/main.cpp)
  target_link_libraries(femdem_custom_driver PRIVATE femdem::femdem)
  femdem_set_warnings(femdem_custom_driver)
  add_executable(femdem_tutorial_coupled examples/tutorial_coupled/main.cpp)
  target_link_libraries(femdem_tutorial_coupled PRIVATE femdem::femdem)
  femdem_set_warnings(femdem_tutorial_coupled)
endif()
