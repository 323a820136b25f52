# bpmcal: the CLI. Links proto and common/ only (docs/architecture.md): no solver, no OpenMP.

add_library(bpmcal_cli_lib STATIC cli_args.cc format.cc)
target_include_directories(bpmcal_cli_lib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_cli_lib PUBLIC bpmcal_grpc absl::status absl::statusor
                      absl::strings absl::str_format)

# spec_io.cc adapts common/formats (spec loading, validation, result writers) for the CLI.
add_executable(bpmcal main.cc commands.cc spec_io.cc experiment_commands.cc campaign_commands.cc)
target_link_libraries(bpmcal PRIVATE bpmcal_cli_lib bpmcal_net bpmcal_formats bpmcal_experiment)
# `campaign submit` imports experiments given by CSV source (common/experiment).
target_compile_definitions(bpmcal PRIVATE BPMCAL_HAVE_EXPERIMENT_IMPORT)

if(BPMCAL_TESTS)
  include(GoogleTest)
  add_executable(bpmcal_client_test client_test.cc)
  target_link_libraries(bpmcal_client_test PRIVATE bpmcal_cli_lib GTest::gtest_main)
  gtest_discover_tests(bpmcal_client_test PROPERTIES LABELS unit TIMEOUT 30)
endif()
