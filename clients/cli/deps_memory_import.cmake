# `locomem memory import` (site calibration): compiled into the CLI together
# with the `memory` subcommand that registers it.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_memory.cc)
  target_sources(locomem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cmd_memory_import.cc)
  target_link_libraries(locomem PRIVATE locomem_agent locomem_memory_store locomem_service_common)
endif()
