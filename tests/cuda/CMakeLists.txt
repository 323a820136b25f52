# CPU-vs-CUDA agreement of the model laws. Built when the CUDA backend is; skips (GTEST_SKIP)
# on a machine without a GPU, such as CI.
if(NOT BPMCAL_HAVE_CUDA)
  return()
endif()
add_executable(cuda_law_agreement_test law_agreement_test.cc)
target_link_libraries(cuda_law_agreement_test PRIVATE bpmcal_cuda GTest::gtest_main)
gtest_discover_tests(cuda_law_agreement_test PROPERTIES LABELS "unit;cuda" DISCOVERY_MODE PRE_TEST)
