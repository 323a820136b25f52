# RunSimulation / ValidateSpec / RecommendedTimeStep through the public API (solver/scenario/run.h).
foreach(name validate run)
  add_executable(scenario_${name}_test ${name}_test.cc)
  target_link_libraries(scenario_${name}_test PRIVATE bpmcal_solver GTest::gtest_main)
  gtest_discover_tests(scenario_${name}_test TEST_PREFIX "scenario." PROPERTIES LABELS unit
                       TIMEOUT 120 DISCOVERY_MODE PRE_TEST)
endforeach()
