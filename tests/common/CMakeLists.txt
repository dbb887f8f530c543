# Tests of the common helpers every layer uses (signal watcher, condition
# names, the config reader with the shared memory sections).
add_executable(locomem_common_tests signal_watcher_test.cc condition_test.cc config_section_test.cc)
target_link_libraries(locomem_common_tests PRIVATE locomem_common locomem_service_common GTest::gtest_main)
locomem_target_defaults(locomem_common_tests)
gtest_discover_tests(locomem_common_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 60)
