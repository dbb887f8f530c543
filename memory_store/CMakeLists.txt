# memory_store
