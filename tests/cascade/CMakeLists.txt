# Tests of the cascade backend (agent/src/cascade): the real local backend,
# pipeline and EmbeddedMemory, the openai backend against the fake server.
add_executable(locomem_cascade_tests
  ${CMAKE_CURRENT_SOURCE_DIR}/../agent/synthetic_frames.cc
  cascade_stream_test.cc
  cascade_load_test.cc
  cascade_decisions_test.cc)
target_link_libraries(locomem_cascade_tests PRIVATE locomem_agent locomem_memory_store locomem_test_support
  GTest::gtest_main Threads::Threads)
target_include_directories(locomem_cascade_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/../agent)
locomem_target_defaults(locomem_cascade_tests)
gtest_discover_tests(locomem_cascade_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cascade")

# `locomem eval --backend cascade` through the real binaries.
add_executable(locomem_cascade_eval_tests cascade_eval_test.cc)
target_link_libraries(locomem_cascade_eval_tests PRIVATE locomem_test_support GTest::gtest_main Threads::Threads)
locomem_target_defaults(locomem_cascade_eval_tests)
add_dependencies(locomem_cascade_eval_tests locomem locomem-synth)
gtest_discover_tests(locomem_cascade_eval_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cascade" TIMEOUT 300)

# The cascade through the real locomem-prediction binary (StreamPredict, Predict).
add_executable(locomem_cascade_service_tests cascade_service_test.cc)
target_link_libraries(locomem_cascade_service_tests PRIVATE locomem_prediction_test_util GTest::gtest_main)
target_include_directories(locomem_cascade_service_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../services)
locomem_target_defaults(locomem_cascade_service_tests)
add_dependencies(locomem_cascade_service_tests locomem-prediction locomem-synth)
gtest_discover_tests(locomem_cascade_service_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "cascade" TIMEOUT 300)
