# RunSimulation / ValidateSpec / RecommendedTimeStep through the public API (solver/scenario/run.h).
# OMP_WAIT_POLICY=passive: ctest -j2 on 2 cores oversubscribes the cores when a test runs 2
# OpenMP threads; spinning threads then wait for a descheduled partner at every barrier.
foreach(name validate run threads limits)
  add_executable(scenario_${name}_test ${name}_test.cc)
  target_link_libraries(scenario_${name}_test PRIVATE bpmcal_solver GTest::gtest_main)
  target_compile_definitions(scenario_${name}_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(scenario_${name}_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                       TIMEOUT 120 ENVIRONMENT "OMP_WAIT_POLICY=passive"
                       DISCOVERY_MODE PRE_TEST)
endforeach()

# Quasi-static report, speed_up and rate-check (solver/scenario/quasistatic.h, rate_check.h).
add_executable(scenario_quasistatic_test quasistatic_test.cc)
target_link_libraries(scenario_quasistatic_test PRIVATE bpmcal_solver GTest::gtest_main)
target_compile_definitions(scenario_quasistatic_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(scenario_quasistatic_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                     TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_MODE PRE_TEST)

# Bits of whole runs pinned across the backend seam (issue 11): examples/ specs, hashed outputs.
add_executable(scenario_seam_bits_test seam_bits_test.cc)
target_link_libraries(scenario_seam_bits_test PRIVATE bpmcal_solver GTest::gtest_main)
target_compile_definitions(scenario_seam_bits_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(scenario_seam_bits_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                     TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_MODE PRE_TEST)

# RunSimulationBatch: members equal to lone runs (solver/scenario/batch.h).
add_executable(scenario_batch_test batch_test.cc)
target_link_libraries(scenario_batch_test PRIVATE bpmcal_solver bpmcal_physics_testing
                      GTest::gtest_main)
target_compile_definitions(scenario_batch_test PRIVATE BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
gtest_discover_tests(scenario_batch_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                     TIMEOUT 300 ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_MODE PRE_TEST)
