# bpmcal_proto: the file formats (scene, scenario, result) — used by the solver.
# bpmcal_grpc:  the wire API (service.proto) with generated gRPC stubs — service only.
set(PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${GEN_DIR}/bpmcal/v1)

function(bpmcal_protoc out_srcs)
  set(srcs)
  foreach(name ${ARGN})
    set(proto ${PROTO_DIR}/bpmcal/v1/${name}.proto)
    set(cc ${GEN_DIR}/bpmcal/v1/${name}.pb.cc)
    set(h ${GEN_DIR}/bpmcal/v1/${name}.pb.h)
    add_custom_command(
      OUTPUT ${cc} ${h}
      COMMAND protobuf::protoc --proto_path=${PROTO_DIR} --cpp_out=${GEN_DIR} ${proto}
      DEPENDS ${proto} protobuf::protoc
      COMMENT "protoc ${name}.proto")
    list(APPEND srcs ${cc})
  endforeach()
  set(${out_srcs} ${srcs} PARENT_SCOPE)
endfunction()

bpmcal_protoc(FORMAT_SRCS scene scenario result experiment campaign bed)
add_library(bpmcal_proto STATIC ${FORMAT_SRCS})
target_include_directories(bpmcal_proto PUBLIC ${GEN_DIR})
target_link_libraries(bpmcal_proto PUBLIC protobuf::libprotobuf)
target_compile_options(bpmcal_proto PRIVATE -w)

if(BPMCAL_SERVICE)
  bpmcal_protoc(SERVICE_SRCS service)
  set(grpc_cc ${GEN_DIR}/bpmcal/v1/service.grpc.pb.cc)
  add_custom_command(
    OUTPUT ${grpc_cc} ${GEN_DIR}/bpmcal/v1/service.grpc.pb.h
    COMMAND protobuf::protoc --proto_path=${PROTO_DIR} --grpc_out=${GEN_DIR}
            --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN} ${PROTO_DIR}/bpmcal/v1/service.proto
    DEPENDS ${PROTO_DIR}/bpmcal/v1/service.proto
    COMMENT "grpc_cpp_plugin service.proto")
  add_library(bpmcal_grpc STATIC ${SERVICE_SRCS} ${grpc_cc})
  target_include_directories(bpmcal_grpc PUBLIC ${GEN_DIR})
  target_link_libraries(bpmcal_grpc PUBLIC bpmcal_proto PkgConfig::GRPCPP)
  target_compile_options(bpmcal_grpc PRIVATE -w)
endif()
