# The adversarial suite (ctest label "adversarial"): attacks by hostile
# clients against the real locomem-prediction and locomem-memory binaries on
# loopback with docs/SECURITY.md's access control: tenant isolation (the
# authorization matrix), absurd timestamps, refused calls that must change
# nothing, per-session state growth, oversized and slow HTTP clients, content
# types and duplicate fields; clients that push (streams that are not read,
# half-open calls, backlogs past their budget). Each test checks status and body, what memory
# holds afterwards, and where it matters /healthz and the server's RSS.
add_library(locomem_adversarial_support STATIC hostile_fixture.cc raw_h2.cc)
target_include_directories(locomem_adversarial_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_adversarial_support PUBLIC locomem_deploy_test_support GTest::gtest)
locomem_target_defaults(locomem_adversarial_support)

foreach(t tenant_isolation_test timestamp_test refusal_test input_rules_test session_state_test
          http_transport_test authorization_matrix_test overload_test pressure_test
          bounds_test budget_test)
  add_executable(locomem_${t} ${t}.cc)
  target_link_libraries(locomem_${t} PRIVATE locomem_adversarial_support GTest::gtest_main)
  locomem_target_defaults(locomem_${t})
  gtest_discover_tests(locomem_${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "adversarial;security" TIMEOUT 120)
  add_dependencies(locomem_${t} locomem-memory locomem-prediction)
endforeach()
