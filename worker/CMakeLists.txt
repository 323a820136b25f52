# bpmcal-worker: register, acquire, run the solver, heartbeat, report.
add_library(bpmcal_worker_lib STATIC backoff.cc heartbeat.cc worker.cc flags.cc metrics.cc
                                     artifact_cache.cc)
target_include_directories(bpmcal_worker_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_worker_lib PUBLIC bpmcal_grpc bpmcal_net bpmcal_metrics bpmcal_formats spdlog::spdlog
                      absl::status absl::statusor absl::strings)

# The CPU JobRunner is separate so that the worker's unit tests do not need the solver.
add_library(bpmcal_worker_cpu STATIC cpu_job_runner.cc)
target_link_libraries(bpmcal_worker_cpu PUBLIC bpmcal_worker_lib bpmcal_solver)

add_executable(bpmcal-worker main.cc)
target_link_libraries(bpmcal-worker PRIVATE bpmcal_worker_cpu)

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_worker_test worker_test.cc backoff_test.cc flags_test.cc
                                   artifact_cache_test.cc)
  target_link_libraries(bpmcal_worker_test PRIVATE bpmcal_worker_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_worker_test PROPERTIES LABELS unit TIMEOUT 60)
endif()
