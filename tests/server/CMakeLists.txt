# Unit tests of the coordinator: lease state machine, store/migrations, gRPC handlers.
# All fast (< 10 s each on 2 cores); label "unit".
foreach(t job_queue_test store_test service_test flags_test tls_test)
  add_executable(${t} ${t}.cc)
  target_link_libraries(${t} PRIVATE bpmcal_server_service GTest::gtest_main)
  target_include_directories(${t} PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(${t} PRIVATE
    BPMCAL_FIXTURES_DIR="${CMAKE_SOURCE_DIR}/tests/fixtures")
  gtest_discover_tests(${t} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
endforeach()

add_executable(coordinator_process_test coordinator_process_test.cc)
target_link_libraries(coordinator_process_test PRIVATE bpmcal_server_store GTest::gtest_main)
target_compile_definitions(coordinator_process_test PRIVATE
  BPMCAL_COORDINATOR_PATH="$<TARGET_FILE:bpmcal-coordinator>")
add_dependencies(coordinator_process_test bpmcal-coordinator)
gtest_discover_tests(coordinator_process_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# Migrations are append-only: released files pinned by sha256; a version-2 database upgraded.
add_executable(migrations_pinned_test migrations_pinned_test.cc)
target_link_libraries(migrations_pinned_test PRIVATE bpmcal_server_service
                      GTest::gtest_main)
target_include_directories(migrations_pinned_test PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_definitions(migrations_pinned_test PRIVATE
  BPMCAL_MIGRATIONS_DIR="${CMAKE_SOURCE_DIR}/migrations")
gtest_discover_tests(migrations_pinned_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# One validator: the same spec through every entry point (validator, spec loader, bpmcal-sim
# validate, SubmitSimulation, RunSimulation) gets the same verdict and message.
if(TARGET bpmcal-sim)
  add_executable(one_validator_test one_validator_test.cc)
  target_link_libraries(one_validator_test PRIVATE bpmcal_server_service bpmcal_solver
                        GTest::gtest_main)
  target_include_directories(one_validator_test PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(one_validator_test PRIVATE BPMCAL_SIM="$<TARGET_FILE:bpmcal-sim>")
  add_dependencies(one_validator_test bpmcal-sim)
  gtest_discover_tests(one_validator_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30
                       ENVIRONMENT "OMP_WAIT_POLICY=passive")
endif()

# Handlers called directly on the in-memory store (no server, no SQLite); ArtifactUpload.
add_executable(handler_test handler_test.cc)
target_link_libraries(handler_test PRIVATE bpmcal_server_service GTest::gtest_main)
target_include_directories(handler_test PRIVATE ${CMAKE_SOURCE_DIR})
gtest_discover_tests(handler_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)

# Start-up checks of the database file (read-only, damaged, created 0600).
add_executable(db_checks_test db_checks_test.cc)
target_link_libraries(db_checks_test PRIVATE bpmcal_server_service GTest::gtest_main)
target_compile_definitions(db_checks_test PRIVATE
  BPMCAL_COORDINATOR_PATH="$<TARGET_FILE:bpmcal-coordinator>")
add_dependencies(db_checks_test bpmcal-coordinator)
gtest_discover_tests(db_checks_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
