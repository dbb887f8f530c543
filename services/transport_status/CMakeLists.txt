# locomem_transport_status: the one mapping of locomem::Status to the
# transports (grpc::Status both ways; HTTP status + JSON error body). Used by
# locomem_security and locomem_service_common, which depend on it and not on
# each other's headers for it.
add_library(locomem_transport_status STATIC src/grpc_status.cc src/http_status.cc)
target_include_directories(locomem_transport_status PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_transport_status PUBLIC locomem_common gRPC::grpc++ PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(locomem_transport_status PROPERTIES POSITION_INDEPENDENT_CODE ON)
locomem_target_defaults(locomem_transport_status)
