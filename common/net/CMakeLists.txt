# bpmcal_net: the client side of a connection to the coordinator (channel, TLS, token,
# deadlines), shared by the worker, the CLI and the service benchmark.
if(NOT BPMCAL_SERVICE)
  return()
endif()
add_library(bpmcal_net STATIC connection.cc default_address.cc server_address.cc)
target_include_directories(bpmcal_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bpmcal_net PUBLIC bpmcal_grpc absl::status absl::statusor absl::strings
                      absl::str_format)
