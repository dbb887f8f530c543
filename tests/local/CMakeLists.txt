# Tests of the local perception backend (agent/src/local) and its dev
# evaluation tool (tools/local-dev).
add_library(locomem_local_eval_support STATIC eval_support.cc)
target_include_directories(locomem_local_eval_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_local_eval_support PUBLIC locomem_agent locomem_memory_store)
locomem_target_defaults(locomem_local_eval_support)

add_executable(locomem_local_eval ${CMAKE_SOURCE_DIR}/tools/local-dev/local_eval.cc)
target_link_libraries(locomem_local_eval PRIVATE locomem_local_eval_support)
target_include_directories(locomem_local_eval PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
locomem_target_defaults(locomem_local_eval)

add_executable(locomem_command_timing ${CMAKE_SOURCE_DIR}/tools/local-dev/command_timing.cc)
target_link_libraries(locomem_command_timing PRIVATE locomem_agent)
target_include_directories(locomem_command_timing PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
locomem_target_defaults(locomem_command_timing)

file(GLOB LOCOMEM_LOCAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
if(LOCOMEM_LOCAL_TEST_SOURCES)
  add_executable(locomem_local_tests ${LOCOMEM_LOCAL_TEST_SOURCES} synthetic_frames.cc)
  target_include_directories(locomem_local_tests PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
  target_link_libraries(locomem_local_tests PRIVATE locomem_local_eval_support GTest::gtest_main spdlog::spdlog)
  target_link_libraries(locomem_local_tests PRIVATE locomem_test_support)
  locomem_target_defaults(locomem_local_tests)
  gtest_discover_tests(locomem_local_tests DISCOVERY_TIMEOUT 60)
endif()
