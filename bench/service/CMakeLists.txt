# bpmcal_bench_service: job cycles/s and dispatch latency of bpmcal-coordinator on loopback.
if(NOT BPMCAL_SERVICE OR NOT TARGET bpmcal-coordinator)
  return()
endif()
add_executable(bpmcal_bench_service service_bench.cc)
target_link_libraries(bpmcal_bench_service PRIVATE bpmcal_net absl::strings)
target_compile_definitions(bpmcal_bench_service PRIVATE
  BPMCAL_COORDINATOR_BIN="$<TARGET_FILE:bpmcal-coordinator>")
add_dependencies(bpmcal_bench_service bpmcal-coordinator)
