# Spoken commands: audio decoding, the recognisers, the domain language model.
add_executable(locomem_speech_tests audio_test.cc recognizer_test.cc hearing_test.cc transcriber_test.cc)
target_link_libraries(locomem_speech_tests PRIVATE locomem_agent locomem_synth locomem_memory_store locomem_test_support GTest::gtest_main
  Threads::Threads)
target_include_directories(locomem_speech_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
locomem_target_defaults(locomem_speech_tests)
gtest_discover_tests(locomem_speech_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "speech")

# Audio through the real locomem-prediction binary (gRPC and REST). One ctest
# test: the suite starts the service once.
add_executable(locomem_speech_service_tests speech_service_test.cc)
target_link_libraries(locomem_speech_service_tests PRIVATE locomem_prediction_test_util locomem_agent locomem_synth
  locomem_test_support PkgConfig::HTTPLIB nlohmann_json::nlohmann_json GTest::gtest_main)
target_include_directories(locomem_speech_service_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/services)
locomem_target_defaults(locomem_speech_service_tests)
add_dependencies(locomem_speech_service_tests locomem-prediction)
add_test(NAME speech.service COMMAND locomem_speech_service_tests)
set_tests_properties(speech.service PROPERTIES LABELS "integration;speech" TIMEOUT 600)

# Spoken decisions replayed from their kept audio (the real service and `locomem decisions`).
add_executable(locomem_speech_replay_tests speech_replay_test.cc)
target_link_libraries(locomem_speech_replay_tests PRIVATE locomem_prediction_test_util locomem_synth
  locomem_test_support GTest::gtest_main)
target_include_directories(locomem_speech_replay_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/services)
locomem_target_defaults(locomem_speech_replay_tests)
add_dependencies(locomem_speech_replay_tests locomem-prediction locomem)
add_test(NAME speech.replay COMMAND locomem_speech_replay_tests)
set_tests_properties(speech.replay PROPERTIES LABELS "integration;speech" TIMEOUT 600)

# The speech tools (locomem-synth --audio, locomem transcribe / predict --audio / eval --audio-dir).
add_executable(locomem_speech_cli_tests speech_cli_test.cc)
target_link_libraries(locomem_speech_cli_tests PRIVATE locomem_agent locomem_synth locomem_test_support
  nlohmann_json::nlohmann_json GTest::gtest_main)
locomem_target_defaults(locomem_speech_cli_tests)
add_dependencies(locomem_speech_cli_tests locomem locomem-synth)
add_test(NAME speech.cli COMMAND locomem_speech_cli_tests)
set_tests_properties(speech.cli PROPERTIES LABELS "integration;speech" TIMEOUT 600)
