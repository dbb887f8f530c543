# The `locomem` command-line tool: one binary, one file per subcommand.
add_executable(locomem main.cc cmd_predict.cc cmd_eval.cc cmd_eval_folds.cc cmd_transcribe.cc cmd_memory.cc
  cmd_memory_import.cc cmd_memory_fit.cc cmd_memory_migrate.cc cmd_decisions.cc mode_arg.cc agent_config_file.cc
  memory_link.cc)
target_include_directories(locomem PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
# predict: the agent in-process with EmbeddedMemory; eval: metrics, report and
# predictors; memory (and memory import, the site calibration): the memory
# service over gRPC (memory_link: its TLS and token) or a database file.
target_link_libraries(locomem PRIVATE locomem_eval locomem_agent locomem_memory_store locomem_service_common
  locomem_common nlohmann_json::nlohmann_json Threads::Threads)
locomem_target_defaults(locomem)
install(TARGETS locomem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
