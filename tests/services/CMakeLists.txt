# Tests of locomem-prediction: unit tests of its parts and the logic
# in-process, and integration tests that launch the real binaries on loopback.
add_library(locomem_prediction_test_util STATIC prediction_test_util.cc)
target_link_libraries(locomem_prediction_test_util PUBLIC locomem_test_support locomem_synth locomem_proto
                                                          gRPC::grpc++ ${OpenCV_LIBS})
target_include_directories(locomem_prediction_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
locomem_target_defaults(locomem_prediction_test_util)

add_executable(prediction_unit_tests admission_budget_test.cc rest_parsing_test.cc session_executor_test.cc session_executor_fairness_test.cc prediction_config_test.cc
                                     prediction_logic_test.cc request_decoding_test.cc decision_query_test.cc)
target_link_libraries(prediction_unit_tests PRIVATE locomem_prediction_core locomem_prediction_test_util GTest::gtest_main)
locomem_target_defaults(prediction_unit_tests)
gtest_discover_tests(prediction_unit_tests DISCOVERY_TIMEOUT 60)

# Integration: need the binaries built first.
add_executable(prediction_integration_tests prediction_grpc_test.cc prediction_rest_test.cc
                                            prediction_degraded_test.cc prediction_clients_test.cc
                                            print_config_test.cc decisions_service_test.cc
                                            decisions_access_test.cc decisions_replay_test.cc
                                            decisions_site_model_test.cc
                                            doc_examples_test.cc)
target_link_libraries(prediction_integration_tests PRIVATE locomem_prediction_test_util locomem_prediction_core
                                                           PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                                                           yaml-cpp SQLite::SQLite3 GTest::gtest_main)
locomem_target_defaults(prediction_integration_tests)
# Decision records kept by a remote locomem-memory.
target_sources(prediction_integration_tests PRIVATE decisions_remote_test.cc)
add_dependencies(prediction_integration_tests locomem-prediction locomem-memory locomem-synth locomem-replay locomem)
if(TARGET locomem_python_stubs)
  add_dependencies(prediction_integration_tests locomem_python_stubs)
endif()
gtest_discover_tests(prediction_integration_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Prediction replicas over shared memory; the PostgreSQL case starts its own
# server (support/postgres_server.h), so the binary is one ctest entry labelled
# `postgres` (add_test keeps both labels).
add_executable(prediction_replicas_tests prediction_replicas_test.cc)
target_link_libraries(prediction_replicas_tests PRIVATE locomem_prediction_test_util GTest::gtest_main)
locomem_target_defaults(prediction_replicas_tests)
add_dependencies(prediction_replicas_tests locomem-prediction locomem-memory locomem)
add_test(NAME prediction_replicas_tests COMMAND prediction_replicas_tests)
set_tests_properties(prediction_replicas_tests PROPERTIES LABELS "integration;postgres" TIMEOUT 600)

# The one Status <-> gRPC / Status -> HTTP mapping (locomem_transport_status).
add_executable(transport_status_tests transport_status_test.cc)
target_link_libraries(transport_status_tests PRIVATE locomem_transport_status nlohmann_json::nlohmann_json
                                                     GTest::gtest_main)
locomem_target_defaults(transport_status_tests)
gtest_discover_tests(transport_status_tests DISCOVERY_TIMEOUT 60)
