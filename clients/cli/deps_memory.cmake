# `locomem memory` administers the memory service (gRPC, RemoteMemory) or a
# database file directly (EmbeddedMemory).
target_link_libraries(locomem PRIVATE locomem_memory_store locomem_service_common)
# TLS / token of the link to a remote memory service (memory and memory import).
target_sources(locomem PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/memory_link.cc)
