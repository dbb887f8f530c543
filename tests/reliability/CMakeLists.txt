# Reliability tests (docs/RELIABILITY.md): bad input, faults, fuzz regressions.

# --- Faults (owner: rel) ---
# LLM fallback + circuit breaker (fake OpenAI server on loopback), memory
# service stopped / killed under load, disk read-only / full, all through the
# real binaries. All carry the `reliability` label (one label: a ";" list
# would be split into separate properties by gtest_discover_tests) and a TIMEOUT.
add_library(locomem_fault_util STATIC fault_util.cc)
target_link_libraries(locomem_fault_util PUBLIC locomem_prediction_test_util locomem_test_support locomem_proto
                                                gRPC::grpc++ PkgConfig::HTTPLIB GTest::gtest)
locomem_target_defaults(locomem_fault_util)

add_executable(reliability_unit_tests circuit_breaker_test.cc llm_fallback_test.cc)
target_link_libraries(reliability_unit_tests PRIVATE locomem_agent locomem_prediction_test_util locomem_test_support
                                                     GTest::gtest_main)
locomem_target_defaults(reliability_unit_tests)
gtest_discover_tests(reliability_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS reliability TIMEOUT 120)

add_executable(reliability_fault_tests llm_fallback_service_test.cc memory_fault_test.cc disk_fault_test.cc)
target_link_libraries(reliability_fault_tests PRIVATE locomem_fault_util locomem_memory_store SQLite::SQLite3
                                                      GTest::gtest_main)
locomem_target_defaults(reliability_fault_tests)
add_dependencies(reliability_fault_tests locomem-prediction locomem-memory)
gtest_discover_tests(reliability_fault_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS reliability TIMEOUT 180)
