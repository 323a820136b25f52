# bpmcal: the CLI. Links proto and common/ only (docs/architecture.md): no solver, no OpenMP.
# The commands and their pure parts are a library so tests can drive them. spec_io.cc adapts
# common/formats (spec loading, validation, result writers) so that `bpmcal simulate` and
# `bpmcal-sim run` write the same files.
add_library(bpmcal_cli_lib STATIC cli_args.cc format.cc json_out.cc cli_context.cc
                                  job_commands.cc job_files.cc commands.cc spec_io.cc
                                  experiment_commands.cc campaign_commands.cc)
target_include_directories(bpmcal_cli_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_cli_lib PUBLIC bpmcal_grpc bpmcal_net bpmcal_formats
                      bpmcal_experiment bpmcal_base absl::status absl::statusor absl::strings
                      absl::str_format)
# `campaign submit` imports experiments given by CSV source (common/experiment).
target_compile_definitions(bpmcal_cli_lib PRIVATE BPMCAL_HAVE_EXPERIMENT_IMPORT)

add_executable(bpmcal main.cc)
target_link_libraries(bpmcal PRIVATE bpmcal_cli_lib)

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_client_test client_test.cc)
  target_link_libraries(bpmcal_client_test PRIVATE bpmcal_cli_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_client_test PROPERTIES LABELS unit TIMEOUT 30)
endif()
