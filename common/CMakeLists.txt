find_package(OpenSSL REQUIRED)  # digest.cc: SHA-256

add_library(locomem_common STATIC src/status.cc src/modes.cc src/mode_text.cc src/text.cc src/frame_set.cc
  src/logging.cc src/command_type.cc src/config/section.cc src/config/environment.cc
  src/signal_watcher.cc src/ids.cc src/digest.cc src/stored_model.cc
  src/calibration_metrics.cc src/condition.cc)
target_include_directories(locomem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_common PUBLIC yaml-cpp Threads::Threads PRIVATE spdlog::spdlog OpenSSL::Crypto)
locomem_target_defaults(locomem_common)
