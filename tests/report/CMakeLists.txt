# `locomem decisions report`: the HTML renderer as a pure function, and the
# page written by the real binary from a real LTM file, loaded in headless
# Chromium (label `chromium`: ctest -L chromium).
add_executable(decision_report_unit_tests decision_report_test.cc)
target_link_libraries(decision_report_unit_tests PRIVATE locomem_decision_report ${OpenCV_LIBS} GTest::gtest_main)
target_include_directories(decision_report_unit_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(decision_report_unit_tests)
gtest_discover_tests(decision_report_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

add_executable(decision_report_browser_tests decision_report_browser_test.cc)
target_link_libraries(decision_report_browser_tests PRIVATE locomem_memory_store locomem_test_support
                                                            SQLite::SQLite3 ${OpenCV_LIBS} GTest::gtest_main)
target_include_directories(decision_report_browser_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_include_directories(decision_report_browser_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../memory)
locomem_target_defaults(decision_report_browser_tests)
add_dependencies(decision_report_browser_tests locomem)
# One ctest entry, so that it keeps all three labels (gtest_discover_tests
# keeps only the first of a list); its cases: --gtest_filter.
add_test(NAME decision_report_browser_tests COMMAND decision_report_browser_tests)
set_tests_properties(decision_report_browser_tests PROPERTIES LABELS "integration;report;chromium" TIMEOUT 300)
