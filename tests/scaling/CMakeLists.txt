# Scaling out: prediction over several memory replicas (gRPC round_robin with
# health checks), two memory replicas over one PostgreSQL, and haproxy in front
# of two prediction replicas (the shipped deploy/haproxy/haproxy.cfg).
# One ctest entry per executable: the labels stay a list (ctest -L loadbalancer).
add_executable(locomem_memory_balancing_test memory_balancing_test.cc)
target_link_libraries(locomem_memory_balancing_test PRIVATE locomem_service_common locomem_test_support
                                                            GTest::gtest_main)
locomem_target_defaults(locomem_memory_balancing_test)
add_test(NAME locomem_memory_balancing_test COMMAND locomem_memory_balancing_test)
set_tests_properties(locomem_memory_balancing_test PROPERTIES LABELS "unit;scaling" TIMEOUT 120)

# Real locomem-memory x2 over the test PostgreSQL + locomem-prediction.
add_executable(locomem_memory_replicas_test memory_replicas_test.cc)
target_link_libraries(locomem_memory_replicas_test PRIVATE locomem_deploy_test_support GTest::gtest_main)
locomem_target_defaults(locomem_memory_replicas_test)
add_dependencies(locomem_memory_replicas_test locomem-memory locomem-prediction)
add_test(NAME locomem_memory_replicas_test COMMAND locomem_memory_replicas_test)
set_tests_properties(locomem_memory_replicas_test PROPERTIES LABELS "integration;scaling;postgres" TIMEOUT 300)

# haproxy (deploy/install-deps.sh) + two locomem-prediction replicas.
add_executable(locomem_load_balancer_test load_balancer_test.cc)
target_link_libraries(locomem_load_balancer_test PRIVATE locomem_deploy_test_support GTest::gtest_main)
locomem_target_defaults(locomem_load_balancer_test)
add_dependencies(locomem_load_balancer_test locomem-prediction)
add_test(NAME locomem_load_balancer_test COMMAND locomem_load_balancer_test)
set_tests_properties(locomem_load_balancer_test PROPERTIES LABELS "integration;scaling;loadbalancer" TIMEOUT 300)
