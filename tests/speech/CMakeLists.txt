# Spoken commands: audio decoding, the recognisers, the domain language model.
add_executable(locomem_speech_tests audio_test.cc recognizer_test.cc)
target_link_libraries(locomem_speech_tests PRIVATE locomem_agent locomem_synth locomem_test_support GTest::gtest_main
  Threads::Threads)
target_include_directories(locomem_speech_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
locomem_target_defaults(locomem_speech_tests)
gtest_discover_tests(locomem_speech_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "speech")
