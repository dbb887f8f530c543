# memory_store unit tests and locomem-memory integration tests.
add_executable(memory_unit_tests
  stm_test.cc
  stm_store_test.cc
  ltm_scoring_test.cc
  ltm_store_test.cc
  ltm_lifecycle_test.cc
  vector_index_test.cc
  ltm_persistence_test.cc
  ltm_schema_migration_test.cc
  ltm_sqlite_file_test.cc
  ltm_models_test.cc
  decision_store_test.cc
  decision_inputs_test.cc
  simd_dot_test.cc
  service_common_test.cc)
target_link_libraries(memory_unit_tests PRIVATE locomem_memory_store locomem_service_common locomem_test_support
                                                SQLite::SQLite3 GTest::gtest_main)
locomem_target_defaults(memory_unit_tests)
# simd_dot_test.cc checks the store's internal kernels (memory_store/src/simd_dot.h).
target_include_directories(memory_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/memory_store/src)
gtest_discover_tests(memory_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;memory")

add_executable(memory_service_tests
  memory_server.cc
  memory_service_test.cc
  memory_durability_test.cc
  remote_memory_test.cc
  memory_models_service_test.cc
  memory_cli_test.cc)
target_link_libraries(memory_service_tests PRIVATE locomem_service_common locomem_test_support SQLite::SQLite3
                                                   GTest::gtest_main)
locomem_target_defaults(memory_service_tests)
add_dependencies(memory_service_tests locomem-memory locomem locomem-synth)
gtest_discover_tests(memory_service_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "integration;memory" TIMEOUT 300)

# The LtmStore behaviour tests again, over a real PostgreSQL started by the
# test process (support/postgres_server.h), plus the PostgreSQL-only cases.
# One ctest entry: one server for every case.
add_executable(ltm_pg_writer ltm_pg_writer.cc)
target_link_libraries(ltm_pg_writer PRIVATE locomem_memory_store)
locomem_target_defaults(ltm_pg_writer)
add_executable(memory_postgres_tests
  ltm_store_test.cc
  ltm_lifecycle_test.cc
  ltm_postgres_test.cc
  stm_store_test.cc
  ltm_migrate_test.cc
  decision_postgres_test.cc
  memory_server.cc
  memory_postgres_service_test.cc)
target_compile_definitions(memory_postgres_tests PRIVATE LOCOMEM_LTM_TEST_POSTGRES)
target_link_libraries(memory_postgres_tests PRIVATE locomem_memory_store locomem_service_common locomem_test_support
                                                    PkgConfig::LIBPQ GTest::gtest_main)
locomem_target_defaults(memory_postgres_tests)
add_dependencies(memory_postgres_tests ltm_pg_writer locomem locomem-memory)
add_test(NAME memory_postgres_tests COMMAND memory_postgres_tests)
set_tests_properties(memory_postgres_tests PROPERTIES LABELS "integration;memory;postgres" TIMEOUT 600)
