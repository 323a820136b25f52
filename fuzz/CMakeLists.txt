# libFuzzer targets (issue 7): built only with -DBPMCAL_FUZZ=ON and clang; scripts/fuzz.sh
# configures, builds and runs them for a bounded time (docs/performance.md "Fuzzing").
#   spec            spec JSON -> ParseJson -> ValidateSpec (limits included) -> JSON round trip
#   result          bytes -> SimulationResult -> CheckResultFinite / CheckResultSize
#   experiment_csv  instrument CSV -> ReadRecords -> DetectStart
#   artifact        PutArtifact chunks -> ArtifactUpload (size limit, kind, SHA-256)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "BPMCAL_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++")
endif()
function(bpmcal_fuzz_target name)
  add_executable(bpmcal_fuzz_${name} ${name}_fuzz.cc ${ARGN})
  target_include_directories(bpmcal_fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_options(bpmcal_fuzz_${name} PRIVATE -fsanitize=fuzzer)
endfunction()

bpmcal_fuzz_target(spec)
target_link_libraries(bpmcal_fuzz_spec PRIVATE bpmcal_formats)
bpmcal_fuzz_target(result)
target_link_libraries(bpmcal_fuzz_result PRIVATE bpmcal_formats)
bpmcal_fuzz_target(experiment_csv)
target_link_libraries(bpmcal_fuzz_experiment_csv PRIVATE bpmcal_experiment)
# The artifact reader is the coordinator's; only its two sources are compiled in (no server
# library, no SQLite), with the wire types of bpmcal_grpc.
find_package(OpenSSL REQUIRED)
bpmcal_fuzz_target(artifact ${CMAKE_SOURCE_DIR}/server/service/artifact_upload.cc
                   ${CMAKE_SOURCE_DIR}/server/service/validate.cc)
target_link_libraries(bpmcal_fuzz_artifact PRIVATE bpmcal_grpc bpmcal_formats OpenSSL::Crypto
                      absl::str_format)
