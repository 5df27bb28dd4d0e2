# femdem's tests: Catch2 test cases, each registered with CTest and labelled
#   unit        fast checks of one component
#   validation  numbers against closed-form or published values
#   slow        the long validation runs (still part of the full suite)
find_package(Catch2 2.13 REQUIRED)
include(Catch)

set(femdem_unit_sources
  main.cpp
  unit/test_shapes.cpp
  unit/test_mesh.cpp
  unit/test_partition.cpp
  unit/test_ranks.cpp
  unit/test_gmsh.cpp
  unit/test_scene.cpp
  unit/test_material.cpp
  unit/test_mohr_coulomb.cpp
  unit/test_tet4_batch.cpp
  unit/test_hex8_reduced.cpp
  unit/test_conversion.cpp
  unit/test_conversion_particles.cpp
  unit/test_crack.cpp
  unit/test_face_contact.cpp
  unit/test_broad_phase.cpp
  unit/test_contact.cpp
  unit/test_kernel.cpp
  unit/test_boundary.cpp
  unit/test_stable_step.cpp
  unit/test_determinism.cpp
  unit/test_parallel.cpp
  unit/test_output.cpp
  unit/test_cli.cpp
  unit/test_hostile.cpp
  unit/test_checkpoint.cpp
  unit/test_parts.cpp
  unit/test_configure.cpp
  unit/test_parameters.cpp
  unit/test_exact_sum.cpp
  unit/test_fuzz_regressions.cpp)
set(femdem_validation_sources
  validation/test_patch.cpp
  validation/test_rotation.cpp
  validation/test_dynamics.cpp
  validation/test_static.cpp
  validation/test_stability.cpp
  validation/test_softening.cpp
  validation/test_dem.cpp
  validation/test_collisions.cpp
  validation/test_hertz.cpp
  validation/test_conversion.cpp
  validation/test_hex8_reduced.cpp)
# A sanitized build (FEMDEM_SANITIZE, .ci/run's second build) runs the unit label only: it
# leaves the validation files out, whose long runs it would not run.
if(FEMDEM_SANITIZE)
  set(femdem_validation_sources)
endif()
# catch_discover_tests splits a test name at ';': such a test would be registered under half its
# name, match nothing and pass without running. Refuse it here.
foreach(source IN LISTS femdem_unit_sources femdem_validation_sources)
  file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${source} named REGEX "TEST_CASE\\(\"[^\"]*;")
  if(named)
    message(FATAL_ERROR "tests/${source}: a TEST_CASE name holds ';' (CTest would run none of it): use ',' instead")
  endif()
endforeach()
add_executable(femdem_tests ${femdem_unit_sources} ${femdem_validation_sources})
target_link_libraries(femdem_tests PRIVATE femdem::femdem Catch2::Catch2)
target_include_directories(femdem_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(femdem_tests PRIVATE
  FEMDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FEMDEM_EXECUTABLE="$<TARGET_FILE:femdem_cli>"
  FEMDEM_SYSTEM_PYTHON="/usr/bin/python3")
femdem_set_warnings(femdem_tests)
add_dependencies(femdem_tests femdem_cli)

catch_discover_tests(femdem_tests TEST_SPEC "[unit]" PROPERTIES LABELS unit)
catch_discover_tests(femdem_tests TEST_SPEC "[validation]~[slow]" PROPERTIES LABELS validation)
catch_discover_tests(femdem_tests TEST_SPEC "[slow]" PROPERTIES LABELS slow)

# ---- every public header compiles on its own (and twice: its guard), so that a user may
# include any one of them first. Built on demand by the test (not by `all`).
if(NOT FEMDEM_SANITIZE)
  file(GLOB_RECURSE femdem_public_headers RELATIVE ${PROJECT_SOURCE_DIR}/include CONFIGURE_DEPENDS
       ${PROJECT_SOURCE_DIR}/include/femdem/*.hpp)
  set(femdem_header_check_sources)
  foreach(header IN LISTS femdem_public_headers)
    string(MAKE_C_IDENTIFIER ${header} id)
    set(source ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
    file(CONFIGURE OUTPUT ${source} CONTENT "#include \"${header}\"\n#include \"${header}\"\n")
    list(APPEND femdem_header_check_sources ${source})
  endforeach()
  add_library(femdem_header_check OBJECT EXCLUDE_FROM_ALL ${femdem_header_check_sources})
  target_link_libraries(femdem_header_check PRIVATE femdem::femdem)
  target_compile_options(femdem_header_check PRIVATE -O0)  # parsing is the point
  add_test(NAME headers.self_contained
    COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target femdem_header_check -j 2)
  set_tests_properties(headers.self_contained PROPERTIES LABELS unit RESOURCE_LOCK build_tree TIMEOUT 1200)
endif()

# ---- compile-fail tests: a policy that misses a member is rejected with one readable message
function(femdem_compile_fail name source expected)
  add_library(${name} OBJECT EXCLUDE_FROM_ALL ${source})
  target_link_libraries(${name} PRIVATE femdem::headers)
  add_test(NAME compile_fail.${name}
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=${name} "-DEXPECTED=${expected}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/expect_one_error.cmake)
  set_tests_properties(compile_fail.${name} PROPERTIES LABELS unit RESOURCE_LOCK build_tree)
endfunction()
femdem_compile_fail(material_without_state compile_fail/material_without_state.cpp
  "femdem::Material: the material has no nested type `State`")
femdem_compile_fail(material_without_update compile_fail/material_without_update.cpp
  "femdem::Material: the material lacks `Real update")
femdem_compile_fail(material_without_moduli compile_fail/material_without_moduli.cpp
  "femdem::Material: the material lacks `ElasticModuli elastic_moduli")
femdem_compile_fail(material_wrong_signature compile_fail/material_wrong_signature.cpp
  "femdem::Material: the material's `density` has the wrong signature; it must be `Real density() const`")
femdem_compile_fail(damping_without_update compile_fail/damping_without_update.cpp
  "femdem::Damping: the damping model lacks `DampedUpdate update")
femdem_compile_fail(damping_wrong_signature compile_fail/damping_wrong_signature.cpp
  "femdem::Damping: the damping model's `update` has the wrong signature; it must be `DampedUpdate update(")
femdem_compile_fail(conversion_without_flag compile_fail/conversion_without_flag.cpp
  "femdem::Simulator: the conversion rule must model femdem::ConversionRule")
femdem_compile_fail(contact_law_without_stiffness compile_fail/contact_law_without_stiffness.cpp
  "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: it lacks `SpringStiffness stiffness")
femdem_compile_fail(contact_law_wrong_signature compile_fail/contact_law_wrong_signature.cpp
  "femdem::contact::ContactLaw: the contact law must model femdem::contact::ContactLaw<Dim>: its `stiffness` has the wrong signature")
femdem_compile_fail(broad_phase_without_pairs compile_fail/broad_phase_without_pairs.cpp
  "femdem::contact::BroadPhase: the broad phase must model femdem::contact::BroadPhase<Dim>")
femdem_compile_fail(shape_without_faces compile_fail/shape_without_faces.cpp
  "femdem::ElementShape: the shape lacks `faces`")

# ---- a program of another Eigen alignment than the library does not link (core/eigen_alignment.hpp)
if(NOT FEMDEM_EIGEN_MAX_STATIC_ALIGN_BYTES STREQUAL "0")
  add_executable(eigen_alignment_mismatch EXCLUDE_FROM_ALL compile_fail/eigen_alignment_mismatch.cpp)
  target_link_libraries(eigen_alignment_mismatch PRIVATE femdem::femdem)
  target_compile_definitions(eigen_alignment_mismatch PRIVATE EIGEN_MAX_STATIC_ALIGN_BYTES=0)
  add_test(NAME compile_fail.eigen_alignment_mismatch
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DTARGET=eigen_alignment_mismatch
            "-DEXPECTED=femdem::abi::eigen_static_alignment_0_bytes"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_fail/expect_link_error.cmake)
  set_tests_properties(compile_fail.eigen_alignment_mismatch PROPERTIES LABELS unit RESOURCE_LOCK build_tree)
endif()

# ---- packaging: a consumer project builds against the installed package
add_test(NAME packaging.find_package_consumer
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/packaging -DCONFIG=$<CONFIG>
          -P ${CMAKE_CURRENT_SOURCE_DIR}/packaging/consumer.cmake)
set_tests_properties(packaging.find_package_consumer PROPERTIES LABELS "slow" RESOURCE_LOCK build_tree
  PASS_REGULAR_EXPRESSION "custom driver: tip deflection.*tutorial: peak.*headers consumer: sigma_xx")
# ---- the coupled tutorial's own check (peak against the UCS, conversions, the balance)
if(FEMDEM_BUILD_EXAMPLES)
  add_test(NAME validation.tutorial_coupled COMMAND femdem_tutorial_coupled)
  set_tests_properties(validation.tutorial_coupled PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "tutorial: peak")
endif()
# ---- the same model as a scene file, through the femdem command
add_test(NAME validation.tutorial_coupled_scene
  COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
          /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/tutorial_coupled/check.py ${CMAKE_CURRENT_BINARY_DIR}/tutorial_scene)
set_tests_properties(validation.tutorial_coupled_scene PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "tutorial scene: OK")

# ---- the groove impact example runs to rest and its charts are drawn
add_test(NAME validation.groove_impact
  COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
          /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/groove_impact/check.py ${CMAKE_CURRENT_BINARY_DIR}/groove_impact)
set_tests_properties(validation.groove_impact PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "groove impact: OK")

# ---- the groove's deformation reference: three meshes, extrapolated (check.py holds the value)
add_test(NAME slow.groove_static_reference
  COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
          /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/groove_impact/static_reference.py ${CMAKE_CURRENT_BINARY_DIR}/groove_static)
set_tests_properties(slow.groove_static_reference PROPERTIES LABELS slow PASS_REGULAR_EXPRESSION "reference floor deflection: 4.40 mm")

# ---- the tensile & shear example: the crack path, slip, the balance, the same conversions on 1, 2 and 3 threads
add_test(NAME validation.tensile_shear
  COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
          /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/tensile_shear/check.py ${CMAKE_CURRENT_BINARY_DIR}/tensile_shear
          --determinism)
set_tests_properties(validation.tensile_shear PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "tensile & shear: OK")

# ---- the seed's cases cut short through the femdem command on 1, 2, 3 and 7 threads: every
# output the same bits (the tensile & shear example's check above does its own, with conversions)
set(determinism_cases uniaxial_compression groove_impact)
set(determinism_end_times 0.003 0.5)
foreach(name end_time IN ZIP_LISTS determinism_cases determinism_end_times)
  add_test(NAME validation.determinism_${name}
    COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_determinism.py
            ${PROJECT_SOURCE_DIR}/examples/${name}/scene.toml ${end_time} ${CMAKE_CURRENT_BINARY_DIR}/determinism_${name})
  set_tests_properties(validation.determinism_${name} PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "determinism .*: OK")
endforeach()

# ---- under mpirun on 2 and 3 ranks (oversubscribed on two cores), scenes cut short give the
# one-process result (tests/cli_ranks.py): the same conversions at the same steps, VTU files and
# probes the same bits, energies within 1e-9. The seed's UCS (face contact), its groove (particles
# and walls), the tensile & shear example to 9 ms (239 conversions, particles, face contact), the
# 3D example (Tet4), and the 3D tension prism of cli_3d.py (165 tetrahedra converted to spheres).
# The groove and the 3D tension also write checkpoints on 2 ranks and restart the first on 2, 3 and 1;
# the UCS and the 3D tension write the blocks as pieces on 1, 2 and 3 ranks ([output] vtk_pieces).
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  set(ranks_cases uniaxial_compression groove_impact tensile_shear uniaxial_compression_3d)
  set(ranks_end_times 0.003 0.3 0.009 0.0008)
  set(ranks_restart_groove_impact --restart)
  set(ranks_restart_uniaxial_compression --pieces)
  foreach(name end_time IN ZIP_LISTS ranks_cases ranks_end_times)
    add_test(NAME validation.ranks_${name}
      COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli> MPIRUN=${MPIEXEC_EXECUTABLE}
              /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_ranks.py
              ${PROJECT_SOURCE_DIR}/examples/${name}/scene.toml ${end_time} ${CMAKE_CURRENT_BINARY_DIR}/ranks_${name} 2 3
              ${ranks_restart_${name}})
    set_tests_properties(validation.ranks_${name} PROPERTIES LABELS "validation;mpi" PASS_REGULAR_EXPRESSION "ranks .*: OK"
      RUN_SERIAL TRUE)
  endforeach()
  add_test(NAME validation.ranks_tension_3d
    COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli> MPIRUN=${MPIEXEC_EXECUTABLE}
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_ranks.py
            ${CMAKE_CURRENT_BINARY_DIR}/cli_3d_fracture/tension/scene.toml 0.012 ${CMAKE_CURRENT_BINARY_DIR}/ranks_tension_3d 2 3
            --restart --pieces)
  set_tests_properties(validation.ranks_tension_3d PROPERTIES LABELS "validation;mpi" PASS_REGULAR_EXPRESSION "ranks .*: OK"
    RUN_SERIAL TRUE FIXTURES_REQUIRED cli_3d_fracture_scenes)
endif()

# ---- 3D scenes through the femdem command against closed forms (tests/cli_3d.py): elastic
# uniaxial and confined compression (also of hexahedra), a [[crack]] across the prism pressed and
# pulled, a sphere bouncing on a Tet4 block, Hondros' Brazilian disc under arc pressures; the rock's UCS and direct tension with tetrahedra converted into spheres
set(cli_3d_groups elastic fracture)
set(cli_3d_cases "uniaxial confined hexahedra crack bounce hondros" "ucs tension")
foreach(group cases IN ZIP_LISTS cli_3d_groups cli_3d_cases)
  separate_arguments(case_list UNIX_COMMAND "${cases}")
  add_test(NAME validation.cli_3d_${group}
    COMMAND ${CMAKE_COMMAND} -E env FEMDEM=$<TARGET_FILE:femdem_cli>
            /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_3d.py ${CMAKE_CURRENT_BINARY_DIR}/cli_3d_${group} ${case_list})
  set_tests_properties(validation.cli_3d_${group} PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "3d scenes: OK"
    FIXTURES_SETUP cli_3d_${group}_scenes)  # (the tension scene is run again under mpirun: validation.ranks_tension_3d)
endforeach()

# ---- beds of 1e5 spheres (settled, poured) on 1, 2, 3 and 7 threads: the same state bits
if(FEMDEM_BUILD_BENCHMARKS)  # (benchmarks/ is added after tests/)
  add_test(NAME validation.determinism_dem_bed
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dem_determinism.py $<TARGET_FILE:femdem_dem_box>
            ${CMAKE_CURRENT_BINARY_DIR}/determinism_dem_bed)
  set_tests_properties(validation.determinism_dem_bed PROPERTIES LABELS validation PASS_REGULAR_EXPRESSION "dem determinism: OK")
endif()

# ---- the speed-against-accuracy script runs (two coarse meshes × three speeds) and draws its chart
add_test(NAME slow.ucs_accuracy_quick
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/benchmarks/ucs_accuracy/run.py --quick
          --femdem $<TARGET_FILE:femdem_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/ucs_accuracy_quick)
set_tests_properties(slow.ucs_accuracy_quick PROPERTIES LABELS slow PASS_REGULAR_EXPRESSION "wrote .*ucs_accuracy.png")
add_test(NAME slow.ucs_accuracy_3d_quick
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/benchmarks/ucs_accuracy/run.py --quick --dimension 3
          --femdem $<TARGET_FILE:femdem_cli> --out ${CMAKE_CURRENT_BINARY_DIR}/ucs_accuracy_3d_quick)
set_tests_properties(slow.ucs_accuracy_3d_quick PROPERTIES LABELS slow PASS_REGULAR_EXPRESSION "wrote .*ucs_accuracy_3d.png")
