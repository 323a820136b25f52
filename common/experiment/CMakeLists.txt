# bpmcal_experiment: instrument CSV import (physics.md §4 in docs/experiments.md). Proto-only:
# it must not link the solver, so the coordinator and the CLI can use it without it.
find_package(OpenSSL REQUIRED)  # SHA-256 of the content hash
add_library(bpmcal_experiment STATIC csv.cc records.cc start_detection.cc grid.cc content_hash.cc import.cc)
target_include_directories(bpmcal_experiment PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_experiment PUBLIC bpmcal_proto absl::status absl::statusor
                      absl::strings PRIVATE OpenSSL::Crypto)
