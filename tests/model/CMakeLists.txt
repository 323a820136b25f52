# Law-level unit tests of solver/model/ (header-only laws, no solver library needed).
foreach(name contact bond aerogel_law simd_bond simd_contact)
  add_executable(model_${name}_test ${name}_test.cc)
  target_link_libraries(model_${name}_test PRIVATE bpmcal_model GTest::gtest_main)
  gtest_discover_tests(model_${name}_test TEST_PREFIX "model." PROPERTIES LABELS unit TIMEOUT 60
                       DISCOVERY_MODE PRE_TEST)
endforeach()
