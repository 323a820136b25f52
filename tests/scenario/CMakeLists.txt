# RunSimulation / ValidateSpec / RecommendedTimeStep through the public API (solver/scenario/run.h).
# OMP_WAIT_POLICY=passive: ctest -j2 on 2 cores oversubscribes the cores when a test runs 2
# OpenMP threads; spinning threads then wait for a descheduled partner at every barrier.
foreach(name validate run limits)
  add_executable(scenario_${name}_test ${name}_test.cc)
  target_link_libraries(scenario_${name}_test PRIVATE bpmcal_solver GTest::gtest_main)
  gtest_discover_tests(scenario_${name}_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                       TIMEOUT 120 ENVIRONMENT "OMP_WAIT_POLICY=passive"
                       DISCOVERY_MODE PRE_TEST)
endforeach()
