# locomem-memory: the gRPC MemoryService over EmbeddedMemory.
add_library(locomem_memory_service STATIC
  memory_config.cc
  memory_service_stm.cc
  memory_service_ltm.cc
  memory_service_model.cc
  memory_service_decisions.cc
  memory_app.cc)
target_include_directories(locomem_memory_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_memory_service PUBLIC locomem_service_common locomem_security locomem_rest locomem_memory_store locomem_proto
                                                    gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog)
locomem_target_defaults(locomem_memory_service)

add_executable(locomem-memory main.cc)
target_include_directories(locomem-memory PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-memory PRIVATE locomem_memory_service)
locomem_target_defaults(locomem-memory)
install(TARGETS locomem-memory RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
