# Pieces shared by the services and their clients: the Status <-> gRPC/HTTP
# mapping, proto <-> domain conversions, RemoteMemory, YAML config helpers,
# shutdown signal handling and Prometheus helpers.
add_library(locomem_service_common STATIC
  src/status_mapping.cc
  src/convert.cc
  src/convert_ltm.cc
  src/remote_memory.cc
  src/config.cc
  src/shutdown.cc
  src/metrics.cc)
target_include_directories(locomem_service_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_service_common
  PUBLIC locomem_common locomem_proto locomem_memory_store gRPC::grpc++ yaml-cpp
         prometheus-cpp::core prometheus-cpp::pull Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
locomem_target_defaults(locomem_service_common)
