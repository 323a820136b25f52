# bpmcal: the CLI. bpmcal_connection (channel, token, deadlines) is shared with the worker and
# the service benchmark.
add_library(bpmcal_connection STATIC connection.cc server_address.cc)
target_include_directories(bpmcal_connection PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_connection PUBLIC bpmcal_grpc absl::status absl::statusor
                      absl::strings absl::str_format)

# The CLI's commands and their pure parts. spec_io.cc adapts solver/io (spec loading, result
# writers) so that `bpmcal simulate` and `bpmcal-sim run` write the same files.
add_library(bpmcal_cli_lib STATIC cli_args.cc format.cc json_out.cc cli_context.cc
                                  job_commands.cc commands.cc spec_io.cc)
target_include_directories(bpmcal_cli_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_cli_lib PUBLIC bpmcal_grpc bpmcal_connection bpmcal_solver
                      absl::status absl::statusor absl::strings absl::str_format)

add_executable(bpmcal main.cc)
target_link_libraries(bpmcal PRIVATE bpmcal_cli_lib)

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_client_test client_test.cc)
  target_link_libraries(bpmcal_client_test PRIVATE bpmcal_cli_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_client_test PROPERTIES LABELS unit TIMEOUT 30)
endif()
