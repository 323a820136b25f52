# bpmcal-worker: register, acquire, run the solver, heartbeat, report.
add_library(bpmcal_worker_lib STATIC backoff.cc heartbeat.cc worker.cc flags.cc metrics.cc
            preflight.cc artifact_cache.cc serial_thread.cc)
target_include_directories(bpmcal_worker_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_worker_lib PUBLIC bpmcal_grpc bpmcal_net bpmcal_metrics bpmcal_formats
                      spdlog::spdlog absl::status absl::statusor absl::strings absl::str_format)

# The CPU JobRunner is separate so that the worker's unit tests do not need the solver.
add_library(bpmcal_worker_cpu STATIC cpu_job_runner.cc solver_job.cc vtk_series.cc)
target_link_libraries(bpmcal_worker_cpu PUBLIC bpmcal_worker_lib bpmcal_solver)

add_executable(bpmcal-worker main.cc)
target_link_libraries(bpmcal-worker PRIVATE bpmcal_worker_cpu)
if(BPMCAL_HAVE_CUDA AND TARGET bpmcal_cuda)  # --backend cuda --device N
  add_library(bpmcal_worker_cuda STATIC cuda_job_runner.cc)
  target_link_libraries(bpmcal_worker_cuda PUBLIC bpmcal_worker_cpu bpmcal_solver bpmcal_cuda)
  target_link_libraries(bpmcal-worker PRIVATE bpmcal_worker_cuda)
  target_compile_definitions(bpmcal-worker PRIVATE BPMCAL_WITH_CUDA=1)
endif()

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_worker_test worker_test.cc backoff_test.cc flags_test.cc
                                   artifact_cache_test.cc)
  target_link_libraries(bpmcal_worker_test PRIVATE bpmcal_worker_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_worker_test PROPERTIES LABELS unit TIMEOUT 60)
  # The VTK budget of job files needs the solver's VTK writer.
  add_executable(bpmcal_worker_cpu_test vtk_series_test.cc)
  target_link_libraries(bpmcal_worker_cpu_test PRIVATE bpmcal_worker_cpu GTest::gtest_main)
  gtest_discover_tests(bpmcal_worker_cpu_test PROPERTIES LABELS unit TIMEOUT 60)
endif()
