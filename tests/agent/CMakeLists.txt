# Tests of locomem_agent (frames, perception JSON, guard, embedders, the
# OpenAI-compatible backend against a fake server, the pipeline).
add_executable(locomem_agent_tests
  synthetic_frames.cc
  frames_test.cc
  jpeg_decoder_test.cc
  event_test.cc
  perception_json_test.cc
  safety_guard_test.cc
  embedders_test.cc
  openai_backend_test.cc
  pipeline_test.cc
  clarity_test.cc
  pipeline_openai_test.cc
  pipeline_decisions_test.cc
  agent_config_test.cc
  cli_predict_test.cc
  upstream_errors_test.cc
  agent_test.cc)
target_link_libraries(locomem_agent_tests PRIVATE locomem_agent locomem_memory_store locomem_test_support
  GTest::gtest_main Threads::Threads)
target_include_directories(locomem_agent_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  # jpeg_decoder_test.cc checks the agent's internal decoder (agent/src/jpeg_decoder.h).
  ${CMAKE_SOURCE_DIR}/agent/src)
locomem_target_defaults(locomem_agent_tests)
gtest_discover_tests(locomem_agent_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "agent")
