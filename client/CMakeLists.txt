# bpmcal: the CLI. bpmcal_connection (channel, token, deadlines) is shared with the worker and
# the service benchmark.
add_library(bpmcal_connection STATIC connection.cc)
target_include_directories(bpmcal_connection PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_connection PUBLIC bpmcal_grpc absl::status absl::statusor
                      absl::strings)

add_library(bpmcal_cli_lib STATIC cli_args.cc format.cc)
target_include_directories(bpmcal_cli_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_cli_lib PUBLIC bpmcal_grpc absl::status absl::statusor
                      absl::strings absl::str_format)

# spec_io.cc adapts solver/io (spec loading, result writers) for the CLI.
add_executable(bpmcal main.cc commands.cc campaign_commands.cc spec_io.cc)
target_link_libraries(bpmcal PRIVATE bpmcal_cli_lib bpmcal_connection bpmcal_solver)
# `campaign submit` imports experiments given by CSV source when the import library exists.
if(EXISTS ${CMAKE_SOURCE_DIR}/common/experiment/import.h)
  target_link_libraries(bpmcal PRIVATE bpmcal_experiment)
  target_compile_definitions(bpmcal PRIVATE BPMCAL_HAVE_EXPERIMENT_IMPORT)
endif()

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_client_test client_test.cc)
  target_link_libraries(bpmcal_client_test PRIVATE bpmcal_cli_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_client_test PROPERTIES LABELS unit TIMEOUT 30)
endif()
