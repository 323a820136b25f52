# Integration tests: real bpmcal-coordinator, bpmcal-worker and bpmcal processes over
# loopback, each test with its own temp folder and SQLite database (label "integration").
if(NOT TARGET bpmcal-coordinator OR NOT TARGET bpmcal-worker OR NOT TARGET bpmcal)
  message(WARNING "tests/integration: bpmcal-coordinator, bpmcal-worker or bpmcal is not "
                  "built; the integration tests are not registered")
  return()
endif()

# Steps of the "long" job of the kill/drain/cancel tests (1 us each, two particles): long
# enough to still be running seconds after it started on one thread (~6 s at the ~1e5
# steps/s measured for this two-particle scene on one core).
set(BPMCAL_ITEST_LONG_STEPS 600000 CACHE STRING "steps of the integration tests' long job")

add_executable(bpmcal_integration_test harness.cc jobs_test.cc edge_test.cc cli_test.cc
                                       campaign_test.cc bed_campaign_test.cc
                                       job_artifacts_test.cc batch_test.cc)
target_include_directories(bpmcal_integration_test PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_integration_test PRIVATE bpmcal_grpc bpmcal_physics_testing SQLite::SQLite3
                      absl::strings absl::status absl::statusor GTest::gtest_main)
target_compile_definitions(bpmcal_integration_test PRIVATE
  BPMCAL_COORDINATOR_BIN="$<TARGET_FILE:bpmcal-coordinator>"
  BPMCAL_WORKER_BIN="$<TARGET_FILE:bpmcal-worker>"
  BPMCAL_CLI_BIN="$<TARGET_FILE:bpmcal>"
  BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BPMCAL_ITEST_LONG_STEPS=${BPMCAL_ITEST_LONG_STEPS})
add_dependencies(bpmcal_integration_test bpmcal-coordinator bpmcal-worker bpmcal)
gtest_discover_tests(bpmcal_integration_test PROPERTIES LABELS integration TIMEOUT 180)

# The README's demo calibration on a reduced budget (examples/demo/run.sh, 24 trials of two
# coarse-bead jobs): about a minute on an idle 2-core machine, several under load, hence its
# own executable and timeout.
add_executable(bpmcal_demo_test harness.cc demo_test.cc)
target_include_directories(bpmcal_demo_test PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_demo_test PRIVATE bpmcal_grpc SQLite::SQLite3 absl::strings
                      absl::status absl::statusor GTest::gtest_main)
target_compile_definitions(bpmcal_demo_test PRIVATE
  BPMCAL_COORDINATOR_BIN="$<TARGET_FILE:bpmcal-coordinator>"
  BPMCAL_WORKER_BIN="$<TARGET_FILE:bpmcal-worker>"
  BPMCAL_CLI_BIN="$<TARGET_FILE:bpmcal>"
  BPMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BPMCAL_BUILD_DIR="${CMAKE_BINARY_DIR}"
  BPMCAL_ITEST_LONG_STEPS=${BPMCAL_ITEST_LONG_STEPS})
add_dependencies(bpmcal_demo_test bpmcal-coordinator bpmcal-worker bpmcal)
gtest_discover_tests(bpmcal_demo_test PROPERTIES LABELS integration TIMEOUT 1800
                     RUN_SERIAL TRUE)
