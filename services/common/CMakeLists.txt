# Pieces shared by the services and their clients: the Status <-> gRPC/HTTP
# mapping, proto <-> domain conversions, RemoteMemory, YAML config helpers
# and Prometheus helpers.
# The one Status -> gRPC/HTTP table, alone so that locomem_security (which
# locomem_service_common itself uses for the remote-memory client) links it too.
add_library(locomem_status_mapping STATIC src/status_mapping.cc)
target_include_directories(locomem_status_mapping PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_status_mapping PUBLIC locomem_common gRPC::grpc++ PRIVATE nlohmann_json::nlohmann_json)
set_target_properties(locomem_status_mapping PROPERTIES POSITION_INDEPENDENT_CODE ON)
locomem_target_defaults(locomem_status_mapping)

add_library(locomem_service_common STATIC
  src/convert.cc
  src/convert_ltm.cc
  src/remote_memory.cc
  src/remote_memory_config.cc
  src/config.cc
  src/metrics.cc)
target_include_directories(locomem_service_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_service_common
  PUBLIC locomem_common locomem_status_mapping locomem_security locomem_proto locomem_memory_store gRPC::grpc++ yaml-cpp
         prometheus-cpp::core prometheus-cpp::pull Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
locomem_target_defaults(locomem_service_common)
