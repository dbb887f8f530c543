# locomem-prediction: gRPC PredictionService + REST gateway around agent/.
# The logic and adapters are a library so that tests link the same code.
add_library(locomem_prediction_core STATIC
  app.cc
  cascade_metrics.cc
  fallback_metrics.cc
  grpc_service.cc
  http_gateway.cc
  memory_link.cc
  prediction_config.cc
  prediction_logic.cc
  prediction_metrics.cc
  request_decoding.cc
  rest_body.cc
  rest_request.cc
  rest_values.cc
  result_convert.cc
  session_executor.cc
  speech_metrics.cc)
target_include_directories(locomem_prediction_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_prediction_core PUBLIC
  locomem_agent locomem_memory_store locomem_service_common locomem_security locomem_proto locomem_common
  gRPC::grpc++ gRPC::grpc++_reflection protobuf::libprotobuf
  PkgConfig::HTTPLIB nlohmann_json::nlohmann_json spdlog::spdlog yaml-cpp
  prometheus-cpp::core Threads::Threads)
locomem_target_defaults(locomem_prediction_core)

add_executable(locomem-prediction main.cc)
target_include_directories(locomem-prediction PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-prediction PRIVATE locomem_prediction_core)
locomem_target_defaults(locomem-prediction)
install(TARGETS locomem-prediction RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
