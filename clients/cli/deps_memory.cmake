# `locomem memory` administers the memory service (gRPC, RemoteMemory) or a
# database file directly (EmbeddedMemory).
target_link_libraries(locomem PRIVATE locomem_memory_store locomem_service_common)
