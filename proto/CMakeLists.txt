# The gRPC API, generated once into one library that services and clients link.
set(LOCOMEM_PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/locomem/v1/types.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/locomem/v1/memory.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/locomem/v1/prediction.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/locomem/v1/decisions.proto)

add_library(locomem_proto STATIC)
target_link_libraries(locomem_proto PUBLIC protobuf::libprotobuf gRPC::grpc++ gRPC::grpc++_reflection)
set(LOCOMEM_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${LOCOMEM_PROTO_OUT})
target_include_directories(locomem_proto SYSTEM PUBLIC ${LOCOMEM_PROTO_OUT})
protobuf_generate(TARGET locomem_proto LANGUAGE cpp PROTOS ${LOCOMEM_PROTOS}
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} /usr/share/grpc-proto /usr/include
  PROTOC_OUT_DIR ${LOCOMEM_PROTO_OUT})
protobuf_generate(TARGET locomem_proto LANGUAGE grpc PROTOS ${LOCOMEM_PROTOS}
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} /usr/share/grpc-proto /usr/include
  PROTOC_OUT_DIR ${LOCOMEM_PROTO_OUT})
set_target_properties(locomem_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# grpc.health.v1 is compiled in too, so that reflection can describe it.
set(HEALTH_PROTO /usr/share/grpc-proto/grpc/health/v1/health.proto)
set(HEALTH_OUT ${LOCOMEM_PROTO_OUT}/grpc/health/v1)
add_custom_command(
  OUTPUT ${HEALTH_OUT}/health.pb.cc ${HEALTH_OUT}/health.pb.h ${HEALTH_OUT}/health.grpc.pb.cc ${HEALTH_OUT}/health.grpc.pb.h
  COMMAND protobuf::protoc --proto_path=/usr/share/grpc-proto --cpp_out=${LOCOMEM_PROTO_OUT}
          --grpc_out=${LOCOMEM_PROTO_OUT} --plugin=protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin> ${HEALTH_PROTO}
  DEPENDS ${HEALTH_PROTO}
  COMMENT "Generating grpc.health.v1")
target_sources(locomem_proto PRIVATE ${HEALTH_OUT}/health.pb.cc ${HEALTH_OUT}/health.grpc.pb.cc)
