# Tests of the local perception backend (agent/src/local), with the dev
# evaluation library of tools/local-dev.
file(GLOB LOCOMEM_LOCAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
add_executable(locomem_local_tests ${LOCOMEM_LOCAL_TEST_SOURCES} synthetic_frames.cc)
target_include_directories(locomem_local_tests PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
target_link_libraries(locomem_local_tests PRIVATE locomem_local_eval_support locomem_test_support locomem_synth
  locomem_memory_store GTest::gtest_main
  spdlog::spdlog)
locomem_target_defaults(locomem_local_tests)
gtest_discover_tests(locomem_local_tests DISCOVERY_TIMEOUT 60)
