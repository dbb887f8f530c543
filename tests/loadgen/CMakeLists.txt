# Tests of locomem-loadgen: histogram, target check, schedule, report JSON,
# RSS sampling, frame sources, runner rules, and runs against the real service.
add_executable(locomem_loadgen_tests
  histogram_test.cc
  target_test.cc
  schedule_test.cc
  report_test.cc
  frames_runner_test.cc
  loadgen_integration_test.cc)
target_link_libraries(locomem_loadgen_tests PRIVATE locomem_loadgen locomem_test_support GTest::gtest_main
                                                    ${OpenCV_LIBS})
target_include_directories(locomem_loadgen_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_loadgen_tests)
# The integration tests launch locomem-loadgen (built first) and
# locomem-prediction (built by the full build; the tests skip without it).
add_dependencies(locomem_loadgen_tests locomem-loadgen)
gtest_discover_tests(locomem_loadgen_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 180)
