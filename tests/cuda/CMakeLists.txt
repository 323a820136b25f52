# CPU-vs-CUDA agreement of the model laws and of whole runs. Built when the CUDA backend is;
# without a GPU (CI) the device tests report SKIPPED with the reason.
if(NOT BPMCAL_HAVE_CUDA)
  return()
endif()
add_executable(cuda_law_agreement_test law_agreement_test.cc)
target_link_libraries(cuda_law_agreement_test PRIVATE bpmcal_cuda GTest::gtest_main)
gtest_discover_tests(cuda_law_agreement_test PROPERTIES LABELS "unit;cuda" DISCOVERY_MODE PRE_TEST)

add_executable(cuda_batch_test batch_test.cc)
target_link_libraries(cuda_batch_test PRIVATE bpmcal_cuda bpmcal_solver bpmcal_physics_testing
                      GTest::gtest_main)
gtest_discover_tests(cuda_batch_test PROPERTIES LABELS "cuda" TIMEOUT 300
                     DISCOVERY_MODE PRE_TEST)

add_executable(cuda_run_agreement_test run_agreement_test.cc)
target_link_libraries(cuda_run_agreement_test PRIVATE bpmcal_cuda bpmcal_solver
                      bpmcal_physics_testing GTest::gtest_main)
gtest_discover_tests(cuda_run_agreement_test PROPERTIES LABELS "cuda" TIMEOUT 300
                     DISCOVERY_MODE PRE_TEST)

# The worker's CUDA runner: the jobs of one acquire as one CUDA batch (worker/cuda_job_runner.cc).
if(TARGET bpmcal_worker_cuda)
  add_executable(cuda_worker_batch_test worker_batch_test.cc)
  target_link_libraries(cuda_worker_batch_test PRIVATE bpmcal_worker_cuda bpmcal_physics_testing
                        GTest::gtest_main)
  gtest_discover_tests(cuda_worker_batch_test PROPERTIES LABELS "cuda" TIMEOUT 300
                       DISCOVERY_MODE PRE_TEST)
endif()

add_executable(cuda_large_scene_test large_scene_test.cc)
target_link_libraries(cuda_large_scene_test PRIVATE bpmcal_cuda bpmcal_solver
                      bpmcal_physics_testing GTest::gtest_main)
gtest_discover_tests(cuda_large_scene_test PROPERTIES LABELS "cuda" TIMEOUT 300
                     DISCOVERY_MODE PRE_TEST)
