# memory_store: STM per worker session, vector indexes, the durable LTM store
# (SQLite system of record) and EmbeddedMemory, the in-process MemoryBackend.

# The MemoryBackend interface alone (header-only): what the agent talks to,
# without linking SQLite, the indexes or the stores behind it.
add_library(locomem_memory_interface INTERFACE)
target_include_directories(locomem_memory_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/interface/include)
target_link_libraries(locomem_memory_interface INTERFACE locomem_common)

add_library(locomem_memory_store STATIC
  src/stm.cc
  src/stm_format.cc
  src/stm_store.cc
  src/postgres_stm.cc
  src/vector_index.cc
  src/simd_dot.cc
  src/exact_index.cc
  src/hnsw_index.cc
  src/hnsw_persist.cc
  src/frame_codes.cc
  src/ltm_scoring.cc
  src/sqlite_db.cc
  src/database_lock.cc
  src/ltm_schema.cc
  src/sqlite_records.cc
  src/postgres_conn.cc
  src/postgres_records.cc
  src/postgres_rows.cc
  src/postgres_schema.cc
  src/ltm_store.cc
  src/ltm_store_load.cc
  src/ltm_store_write.cc
  src/ltm_store_decisions.cc
  src/decision_codec.cc
  src/decision_chain.cc
  src/decision_sqlite.cc
  src/postgres_decisions.cc
  src/postgres_decision_log.cc
  src/decision_inputs_sqlite.cc
  src/ltm_store_query.cc
  src/ltm_store_models.cc
  src/ltm_store_follow.cc
  src/ltm_migrate.cc
  src/embedded_memory.cc)
target_include_directories(locomem_memory_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                                PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(locomem_memory_store SYSTEM PRIVATE ${HNSWLIB_INCLUDE_DIR})
target_link_libraries(locomem_memory_store PUBLIC locomem_memory_interface locomem_common Threads::Threads
                                           PRIVATE SQLite::SQLite3 PkgConfig::LIBPQ Eigen3::Eigen nlohmann_json::nlohmann_json)
locomem_target_defaults(locomem_memory_store)
