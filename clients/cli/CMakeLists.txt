# The `locomem` command-line tool: one binary, one file per subcommand.
# The decision report's HTML renderer is a library of its own so that its unit
# tests link it without the rest of the tool.
add_library(locomem_decision_report STATIC decision_report.cc decision_report_chart.cc report_thumbnails.cc)
target_include_directories(locomem_decision_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_decision_report PUBLIC locomem_memory_store locomem_eval_core locomem_common
                                              PRIVATE ${OpenCV_LIBS})
target_include_directories(locomem_decision_report SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_decision_report)

add_executable(locomem main.cc cmd_predict.cc cmd_eval.cc cmd_eval_folds.cc cmd_transcribe.cc cmd_memory.cc
  cmd_memory_import.cc cmd_memory_fit.cc cmd_memory_migrate.cc cmd_decisions.cc cmd_decisions_report.cc
  cmd_decisions_replay.cc
  mode_arg.cc agent_config_file.cc memory_link.cc)
target_include_directories(locomem PRIVATE ${CLI11_INCLUDE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
# The version the decision report names.
target_compile_definitions(locomem PRIVATE LOCOMEM_TOOL_VERSION="${PROJECT_VERSION}")
# predict: the agent in-process with EmbeddedMemory; eval: metrics, report and
# predictors; memory (and memory import, the site calibration): the memory
# service over gRPC (memory_link: its TLS and token) or a database file.
target_link_libraries(locomem PRIVATE locomem_decision_report locomem_eval locomem_agent locomem_memory_store
  locomem_service_common locomem_result_convert locomem_common nlohmann_json::nlohmann_json Threads::Threads)
locomem_target_defaults(locomem)
install(TARGETS locomem RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
