# `locomem eval` needs the eval library (metrics, report, predictors).
if(TARGET locomem_eval)
  target_link_libraries(locomem PRIVATE locomem_eval)
else()
  message(FATAL_ERROR "clients/cli/cmd_eval.cc needs locomem_eval (clients/eval, agent and memory_store)")
endif()
