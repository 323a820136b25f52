# bpmcal_bench_campaign: coordinator overhead per trial with instant fake jobs, and the replay
# time of a 1,000-trial campaign at start-up (docs/performance.md).
if(NOT BPMCAL_SERVICE OR NOT TARGET bpmcal_server_campaign)
  return()
endif()
add_executable(bpmcal_bench_campaign campaign_bench.cc)
target_include_directories(bpmcal_bench_campaign PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_bench_campaign PRIVATE bpmcal_server_campaign)
