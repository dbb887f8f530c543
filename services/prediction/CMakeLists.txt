# locomem-prediction: gRPC PredictionService + REST gateway around agent/.
# The logic and adapters are a library so that tests link the same code.
add_library(locomem_prediction_core STATIC
  # transport
  src/transport/grpc_service.cc
  src/transport/blocking_pool.cc
  src/transport/http_gateway.cc
  src/transport/request_decoding.cc
  src/transport/rest_body.cc
  src/transport/rest_request.cc
  src/transport/rest_values.cc
  src/transport/stream_writer.cc
  src/transport/call_guard.cc
  src/transport/decision_grpc_service.cc
  src/transport/http_decision_routes.cc
  src/transport/rest_decisions.cc
  # logic
  src/logic/admission_control.cc
  src/logic/arrival_lateness.cc
  src/logic/deadline_timer.cc
  src/logic/decision_access.cc
  src/logic/decision_page_token.cc
  src/logic/memory_link.cc
  src/logic/prediction_logic.cc
  src/logic/prediction_stages.cc
  src/logic/session_executor.cc
  # wiring
  src/wiring/app.cc
  src/wiring/prediction_config.cc
  src/wiring/inputs_pruner.cc
  # metrics
  src/metrics/cascade_metrics.cc
  src/metrics/fallback_metrics.cc
  src/metrics/prediction_metrics.cc
  src/metrics/speech_metrics.cc)
target_include_directories(locomem_prediction_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_prediction_core PUBLIC
  locomem_agent locomem_memory_store locomem_service_common locomem_result_convert locomem_security locomem_rest locomem_proto
  locomem_common
  gRPC::grpc++ gRPC::grpc++_reflection protobuf::libprotobuf
  PkgConfig::HTTPLIB nlohmann_json::nlohmann_json spdlog::spdlog yaml-cpp
  prometheus-cpp::core Threads::Threads)
locomem_target_defaults(locomem_prediction_core)

add_executable(locomem-prediction main.cc)
target_include_directories(locomem-prediction PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-prediction PRIVATE locomem_prediction_core)
locomem_target_defaults(locomem-prediction)
install(TARGETS locomem-prediction RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
