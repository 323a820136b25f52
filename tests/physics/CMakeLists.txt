# Physics validation of the kernel through its public API (solver/scenario/run.h):
# impacts vs Hertz, restitution, friction, rolling resistance, momentum, bonded-pair
# oscillations, determinism, end-to-end compaction. Label "physics"; each binary runs in
# seconds. docs/validation.md tabulates theory, tolerance and measured error.
add_library(bpmcal_physics_testing STATIC physics_testing.cc)
target_link_libraries(bpmcal_physics_testing PUBLIC bpmcal_solver GTest::gtest)

set(BPMCAL_PHYSICS_TESTS impact friction momentum bond_oscillation determinism compaction
    oblique_impact history_start walls law_rules rigid_rotation building_blocks beam bed kernel_isa)
foreach(name ${BPMCAL_PHYSICS_TESTS})
  add_executable(physics_${name}_test ${name}_test.cc)
  target_link_libraries(physics_${name}_test PRIVATE bpmcal_physics_testing GTest::gtest_main)
  gtest_discover_tests(physics_${name}_test
                       TEST_PREFIX "physics."
                       PROPERTIES LABELS physics TIMEOUT 120
                                  # libgomp's spinning barriers stall when ctest -j2 runs two
                                  # multi-threaded tests on 2 cores; passive waits do not.
                                  ENVIRONMENT "OMP_WAIT_POLICY=passive"
                       DISCOVERY_MODE PRE_TEST)
endforeach()
# Packed beds read their fixtures from the source tree.
target_compile_definitions(physics_bed_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
