# Synthetic data generator: renders a small dataset in the reference format
# (data.json + images/<id>.jpg 3x3 grids) for tests, demos and load generation.
add_library(locomem_synth STATIC src/walk.cc src/phrasing.cc src/render_scenes.cc src/render_climb.cc
                                 src/render_common.cc src/writer.cc src/speech.cc)
target_include_directories(locomem_synth PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Spoken commands (speech.h) reuse the agent's WAV decoding and resampling.
target_link_libraries(locomem_synth PUBLIC locomem_common ${OpenCV_LIBS} PRIVATE nlohmann_json::nlohmann_json
  locomem_agent)
target_include_directories(locomem_synth SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_synth)

add_executable(locomem-synth src/main.cc)
target_include_directories(locomem-synth PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-synth PRIVATE locomem_synth nlohmann_json::nlohmann_json)
locomem_target_defaults(locomem-synth)
install(TARGETS locomem-synth RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
