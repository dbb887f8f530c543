# Example clients of locomem-prediction:
#  - locomem-replay (C++): replays a dataset directory (data.json + images/)
#    through gRPC Predict or StreamPredict and prints each prediction.
#  - python/locomem_client.py (Debian's python3-grpcio): its stubs are generated
#    from proto/ into the build tree at build time, never committed.
add_executable(locomem-replay replay_client.cc)
target_include_directories(locomem-replay PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-replay PRIVATE locomem_proto locomem_common locomem_transport_status nlohmann_json::nlohmann_json
                                             gRPC::grpc++ Threads::Threads)
locomem_target_defaults(locomem-replay)
install(TARGETS locomem-replay RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Python stubs: ${CMAKE_BINARY_DIR}/python/locomem/v1/*_pb2*.py
find_program(LOCOMEM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(LOCOMEM_GRPC_PYTHON_PLUGIN NAMES grpc_python_plugin)
if(LOCOMEM_SYSTEM_PYTHON AND LOCOMEM_GRPC_PYTHON_PLUGIN)
  set(LOCOMEM_PY_OUT ${CMAKE_BINARY_DIR}/python)
  set(LOCOMEM_PY_PROTOS
    ${CMAKE_SOURCE_DIR}/proto/locomem/v1/types.proto
    ${CMAKE_SOURCE_DIR}/proto/locomem/v1/memory.proto
    ${CMAKE_SOURCE_DIR}/proto/locomem/v1/prediction.proto
    ${CMAKE_SOURCE_DIR}/proto/locomem/v1/decisions.proto)
  set(LOCOMEM_PY_STUBS
    ${LOCOMEM_PY_OUT}/locomem/v1/types_pb2.py
    ${LOCOMEM_PY_OUT}/locomem/v1/prediction_pb2.py
    ${LOCOMEM_PY_OUT}/locomem/v1/prediction_pb2_grpc.py
    ${LOCOMEM_PY_OUT}/locomem/v1/memory_pb2.py
    ${LOCOMEM_PY_OUT}/locomem/v1/decisions_pb2.py
    ${LOCOMEM_PY_OUT}/locomem/v1/decisions_pb2_grpc.py)
  add_custom_command(
    OUTPUT ${LOCOMEM_PY_STUBS}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${LOCOMEM_PY_OUT}
    # The system protoc (3.21, proto3 `optional`) with gRPC's Python plugin,
    # both from install-deps.sh; python3-grpc-tools bundles a protoc 3.5.
    COMMAND protobuf::protoc -I${CMAKE_SOURCE_DIR}/proto -I/usr/include --python_out=${LOCOMEM_PY_OUT}
            --grpc_out=${LOCOMEM_PY_OUT} --plugin=protoc-gen-grpc=${LOCOMEM_GRPC_PYTHON_PLUGIN} ${LOCOMEM_PY_PROTOS}
    DEPENDS ${LOCOMEM_PY_PROTOS}
    COMMENT "Generating Python gRPC stubs into ${LOCOMEM_PY_OUT}")
  add_custom_target(locomem_python_stubs ALL DEPENDS ${LOCOMEM_PY_STUBS})
endif()
