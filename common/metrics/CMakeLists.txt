# Prometheus text exposition and a tiny HTTP/1.0 responder, shared by the coordinator and
# the worker (their --metrics-listen).
add_library(bpmcal_metrics STATIC metrics.cc http_server.cc)
target_include_directories(bpmcal_metrics PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_metrics PUBLIC absl::status absl::statusor absl::strings
                      Threads::Threads)
