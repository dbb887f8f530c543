# Google Benchmark suites, one executable per area (docs/PERFORMANCE.md,
# scripts/bench.sh). Fixture sizes are set through LOCOMEM_BENCH_* variables.
# The latency histogram of locomem-loadgen is compiled in directly, so that
# the in-process benchmarks do not pull in gRPC.
add_library(locomem_bench_support STATIC bench_support.cc)
target_include_directories(locomem_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The latency histogram is the load generator's (locomem/loadgen/histogram.h).
target_link_libraries(locomem_bench_support PUBLIC benchmark::benchmark locomem_common locomem_loadgen
                                            PRIVATE locomem_agent locomem_synth nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(locomem_bench_support SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_bench_support)

# Every suite is built with the tests too (scripts/test.sh, CI), and ctest
# checks that it starts and registers its benchmarks (label bench); running
# them is scripts/bench.sh's job.
function(locomem_add_bench area)
  add_executable(locomem_bench_${area} bench_${area}.cc)
  target_link_libraries(locomem_bench_${area} PRIVATE locomem_bench_support ${ARGN})
  locomem_target_defaults(locomem_bench_${area})
  if(LOCOMEM_BUILD_TESTS)
    add_test(NAME Bench.${area}ListsItsBenchmarks COMMAND locomem_bench_${area} --benchmark_list_tests)
    set_tests_properties(Bench.${area}ListsItsBenchmarks PROPERTIES LABELS bench)
  endif()
endfunction()

locomem_add_bench(frames locomem_agent)
locomem_add_bench(perception locomem_agent)
locomem_add_bench(pipeline locomem_agent locomem_memory_store)
locomem_add_bench(stm locomem_memory_store)
locomem_add_bench(ltm locomem_memory_store)
locomem_add_bench(kernels locomem_memory_store)
# The kernels are the store's internals (memory_store/src/simd_dot.h).
target_include_directories(locomem_bench_kernels PRIVATE ${CMAKE_SOURCE_DIR}/memory_store/src)
locomem_add_bench(decisions locomem_memory_store SQLite::SQLite3)
locomem_add_bench(speech locomem_agent locomem_synth)

# The echo service is compiled into the bench only (test-only proto).
locomem_add_bench(service locomem_prediction_core locomem_proto spdlog::spdlog)
set(LOCOMEM_BENCH_PROTO_OUT ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${LOCOMEM_BENCH_PROTO_OUT})
target_sources(locomem_bench_service PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/echo.proto)
protobuf_generate(TARGET locomem_bench_service LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${LOCOMEM_BENCH_PROTO_OUT})
protobuf_generate(TARGET locomem_bench_service LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${LOCOMEM_BENCH_PROTO_OUT})
target_include_directories(locomem_bench_service SYSTEM PRIVATE ${LOCOMEM_BENCH_PROTO_OUT})

# Scale-out figures over a PostgreSQL database (LOCOMEM_PG_DSN); a plain
# program, not a Google Benchmark suite: it reports distributions of lag.
add_executable(locomem_bench_scaleout bench_scaleout.cc)
target_link_libraries(locomem_bench_scaleout PRIVATE locomem_bench_support locomem_memory_store Threads::Threads)
locomem_target_defaults(locomem_bench_scaleout)
# Decision records in PostgreSQL (LOCOMEM_PG_DSN): list and verify at scale.
add_executable(locomem_bench_decisions_pg bench_decisions_pg.cc)
target_link_libraries(locomem_bench_decisions_pg PRIVATE locomem_bench_support locomem_memory_store PkgConfig::LIBPQ)
locomem_target_defaults(locomem_bench_decisions_pg)
