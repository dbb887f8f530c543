# Tests of locomem eval (metrics, outputs, report, runner) and the synthetic
# data generator.
add_executable(eval_core_test metrics_test.cc output_test.cc synth_test.cc folds_test.cc test_records.cc)
target_link_libraries(eval_core_test PRIVATE locomem_eval_core locomem_synth locomem_test_support GTest::gtest_main)
locomem_target_defaults(eval_core_test)
gtest_discover_tests(eval_core_test DISCOVERY_TIMEOUT 60)

file(GLOB LOCOMEM_EVAL_E2E_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e_*.cc)
add_executable(eval_e2e_test ${LOCOMEM_EVAL_E2E_SOURCES})
target_link_libraries(eval_e2e_test PRIVATE locomem_eval locomem_synth locomem_test_support GTest::gtest_main)
locomem_target_defaults(eval_e2e_test)
# The CLI tests launch the real binaries.
add_dependencies(eval_e2e_test locomem locomem-synth)
add_dependencies(eval_e2e_test locomem-prediction)
# A regression must fail, not hang CI: every e2e test is bounded.
gtest_discover_tests(eval_e2e_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 240)
