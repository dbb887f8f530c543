# locomem_eval: dataset loading, metrics, JSON/JSONL output, HTML/Markdown/SVG
# report and the replay runner (`locomem eval`).
#   locomem_eval_core  pure parts, no agent or network dependency
#   locomem_eval       + the predictors (in-process pipeline, gRPC service)
add_library(locomem_eval_core STATIC
  src/dataset.cc src/metrics.cc src/summary.cc src/result.cc src/json_output.cc
  src/kde.cc src/svg.cc src/report_charts.cc src/report.cc src/runner.cc
  src/folds.cc src/fold_figures.cc src/folds_json.cc src/folds_table.cc)
target_include_directories(locomem_eval_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(locomem_eval_core PUBLIC locomem_common nlohmann_json::nlohmann_json Threads::Threads)
locomem_target_defaults(locomem_eval_core)

add_library(locomem_eval STATIC src/inprocess_predictor.cc src/remote_predictor.cc)
target_include_directories(locomem_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(locomem_eval PUBLIC locomem_eval_core locomem_agent locomem_memory_store locomem_proto
  PRIVATE locomem_transport_status)
locomem_target_defaults(locomem_eval)
