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

# Start-up checks of the database file (read-only, damaged, created 0600).
add_executable(db_checks_test db_checks_test.cc)
target_link_libraries(db_checks_test PRIVATE bpmcal_server_service GTest::gtest_main)
target_compile_definitions(db_checks_test PRIVATE
  BPMCAL_COORDINATOR_PATH="$<TARGET_FILE:bpmcal-coordinator>")
add_dependencies(db_checks_test bpmcal-coordinator)
gtest_discover_tests(db_checks_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 30)
