# `locomem predict` runs the agent in-process with EmbeddedMemory.
target_link_libraries(locomem PRIVATE locomem_agent locomem_memory_store nlohmann_json::nlohmann_json)
