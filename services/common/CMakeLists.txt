# Pieces shared by the services and their clients: proto <-> domain
# conversions, RemoteMemory, the shared stm:/ltm: config sections and
# Prometheus helpers. The Status <-> gRPC/HTTP mapping is locomem_transport_status.
add_library(locomem_service_common STATIC
  src/convert.cc
  src/convert_ltm.cc
  src/convert_model.cc
  src/convert_decision.cc
  src/remote_decisions.cc
  src/remote_memory.cc
  src/remote_memory_config.cc
  src/memory_sections.cc
  src/metrics.cc)
target_include_directories(locomem_service_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_service_common
  PUBLIC locomem_common locomem_transport_status locomem_security locomem_proto locomem_memory_store gRPC::grpc++ yaml-cpp
         prometheus-cpp::core prometheus-cpp::pull Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
locomem_target_defaults(locomem_service_common)

# The agent's answer in the API's terms (locomem/service/result_convert.h):
# the one piece that knows both the agent and the API, shared by the
# prediction service and `locomem predict`.
add_library(locomem_result_convert STATIC src/result_convert.cc)
target_include_directories(locomem_result_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_result_convert PUBLIC locomem_service_common locomem_agent locomem_proto)
locomem_target_defaults(locomem_result_convert)
