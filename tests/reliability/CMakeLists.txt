# Reliability tests (docs/RELIABILITY.md): bad input, faults, fuzz regressions.

# --- Bad input (owner: badin) ---
# Table-driven malformed requests over gRPC and REST against the real binaries.
# Each binary starts its services once and runs all its cases, so each is one
# ctest test (gtest_discover_tests would relaunch the services per case).
add_library(locomem_bad_input_cases STATIC bad_input_cases.cc)
target_link_libraries(locomem_bad_input_cases PUBLIC locomem_prediction_test_util locomem_synth locomem_proto
                                                     PkgConfig::HTTPLIB GTest::gtest)
locomem_target_defaults(locomem_bad_input_cases)

foreach(transport grpc rest)
  add_executable(bad_input_${transport}_tests bad_input_${transport}_test.cc)
  target_link_libraries(bad_input_${transport}_tests PRIVATE locomem_bad_input_cases nlohmann_json::nlohmann_json
                                                             GTest::gtest_main)
  locomem_target_defaults(bad_input_${transport}_tests)
  add_dependencies(bad_input_${transport}_tests locomem-prediction locomem-memory)
  add_test(NAME reliability.bad_input_${transport} COMMAND bad_input_${transport}_tests)
  set_tests_properties(reliability.bad_input_${transport} PROPERTIES LABELS "integration;reliability" TIMEOUT 600)
endforeach()

# Crashing inputs found by the fuzz targets (fuzz/), replayed as unit tests.
add_executable(bad_input_fuzz_regression_tests bad_input_fuzz_regression_test.cc)
target_link_libraries(bad_input_fuzz_regression_tests PRIVATE locomem_prediction_core locomem_agent
                                                              GTest::gtest_main)
locomem_target_defaults(bad_input_fuzz_regression_tests)
gtest_discover_tests(bad_input_fuzz_regression_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;reliability")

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
