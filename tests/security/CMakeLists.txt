# locomem_security (services/security): its unit tests, and TLS, mTLS and
# tokens on real gRPC and HTTP servers (certificates from
# locomem_deploy_test_support, tests/deploy).
foreach(t security_unit_test grpc_security_test http_security_test)
  add_executable(locomem_${t} ${t}.cc)
  target_link_libraries(locomem_${t} PRIVATE locomem_deploy_test_support GTest::gtest_main)
  locomem_target_defaults(locomem_${t})
  gtest_discover_tests(locomem_${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "deploy;security" TIMEOUT 180)
endforeach()
