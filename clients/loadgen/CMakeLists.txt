# locomem-loadgen: open-loop load generator (gRPC unary/stream, REST) with an
# HDR-style latency histogram. The library is what the tests link.
add_library(locomem_loadgen STATIC
  src/histogram.cc
  src/target.cc
  src/schedule.cc
  src/report.cc
  src/frame_source.cc
  src/rss.cc
  src/runner.cc
  src/grpc_common.cc
  src/grpc_unary_driver.cc
  src/grpc_stream_driver.cc
  src/rest_driver.cc)
target_include_directories(locomem_loadgen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(locomem_loadgen
  PUBLIC locomem_common nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE locomem_proto locomem_transport_status locomem_synth PkgConfig::HTTPLIB ${OpenCV_LIBS})
target_include_directories(locomem_loadgen SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_loadgen)

add_executable(locomem-loadgen src/main.cc)
target_include_directories(locomem-loadgen PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-loadgen PRIVATE locomem_loadgen)
locomem_target_defaults(locomem-loadgen)
install(TARGETS locomem-loadgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
