# Development tools of the local perception backend (agent/src/local):
#   locomem_local_eval      the recording replayed through the local backend
#                           (conditions, calibration, time-ordered folds,
#                           frames-only place kNN), with --set of any tuning
#   locomem_command_timing  the command model alone: misses and timing
# and the evaluation library they share with tests/local.
add_library(locomem_local_eval_support STATIC eval_support.cc)
target_include_directories(locomem_local_eval_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_local_eval_support PUBLIC locomem_agent locomem_memory_store)
locomem_target_defaults(locomem_local_eval_support)

add_executable(locomem_local_eval local_eval.cc)
target_link_libraries(locomem_local_eval PRIVATE locomem_local_eval_support)
target_include_directories(locomem_local_eval PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
locomem_target_defaults(locomem_local_eval)

add_executable(locomem_command_timing command_timing.cc)
target_link_libraries(locomem_command_timing PRIVATE locomem_agent)
target_include_directories(locomem_command_timing PRIVATE ${CMAKE_SOURCE_DIR}/agent/src/local)
locomem_target_defaults(locomem_command_timing)
