add_library(locomem_common STATIC src/status.cc src/modes.cc src/text.cc src/frame_set.cc src/types.cc)
target_include_directories(locomem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
locomem_target_defaults(locomem_common)
