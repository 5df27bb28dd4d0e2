# libFuzzer harnesses of femdem's readers (tools/fuzz.sh configures, builds and runs them).
# The readers are compiled alone here, so that a fuzzing build does not wait for the driver.
add_library(femdem_readers STATIC
  $<TARGET_OBJECTS:femdem_cgal_glue>
  ${PROJECT_SOURCE_DIR}/src/io/scene.cpp
  ${PROJECT_SOURCE_DIR}/src/io/gmsh.cpp
  ${PROJECT_SOURCE_DIR}/src/io/particles_csv.cpp
  ${PROJECT_SOURCE_DIR}/src/io/input_file.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/mesh.cpp
  ${PROJECT_SOURCE_DIR}/src/mesh/skin.cpp)
target_link_libraries(femdem_readers PUBLIC femdem_headers PRIVATE $<LINK_ONLY:CGAL::CGAL> tomlplusplus::tomlplusplus)
foreach(target scene gmsh particles)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE femdem_readers)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
