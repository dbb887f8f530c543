# Deployment tests: the services with security wired in (TLS, mTLS, tokens,
# rate limits) end to end, the locomem-probe binary, the deployment files
# (YAML, Dockerfile, systemd) and the .deb install test. The security
# library's own tests are in tests/security (they share the certificates and
# test servers of locomem_deploy_test_support).
add_library(locomem_deploy_test_support STATIC cert_fixture.cc test_servers.cc service_launch.cc)
target_include_directories(locomem_deploy_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locomem_deploy_test_support PUBLIC locomem_security locomem_rest locomem_proto locomem_test_support
  locomem_synth ${OpenCV_LIBS} GTest::gtest)
locomem_target_defaults(locomem_deploy_test_support)

foreach(t probe_test)
  add_executable(locomem_${t} ${t}.cc)
  target_link_libraries(locomem_${t} PRIVATE locomem_deploy_test_support GTest::gtest_main)
  locomem_target_defaults(locomem_${t})
  gtest_discover_tests(locomem_${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "deploy;security" TIMEOUT 180)
endforeach()
# The real service binaries with security wired in (TLS, tokens, roles,
# rate limits) and their config loaders.
add_executable(locomem_service_security_test service_security_test.cc)
target_link_libraries(locomem_service_security_test PRIVATE locomem_deploy_test_support GTest::gtest_main)
locomem_target_defaults(locomem_service_security_test)
gtest_discover_tests(locomem_service_security_test DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "deploy;security" TIMEOUT 300)
# The real binaries with security from config files and the environment:
# roles on every RPC/route, TLS/mTLS and certificate identities, rate limits,
# secrets kept out of the logs, the prediction -> memory link with TLS + token.
foreach(t prediction_auth_test memory_rpc_auth_test prediction_tls_test prediction_limits_test
          prediction_secrets_test remote_memory_security_test)
  add_executable(locomem_${t} ${t}.cc)
  target_link_libraries(locomem_${t} PRIVATE locomem_deploy_test_support GTest::gtest_main)
  locomem_target_defaults(locomem_${t})
  gtest_discover_tests(locomem_${t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "deploy;security" TIMEOUT 300)
  add_dependencies(locomem_${t} locomem-memory locomem locomem-prediction)
endforeach()
target_link_libraries(locomem_memory_rpc_auth_test PRIVATE locomem_service_common)  # RemoteMemory
add_dependencies(locomem_service_security_test locomem-memory)
add_dependencies(locomem_probe_test locomem-probe)

# Static checks of deploy/: every YAML parses, the Dockerfile builds with the
# same dependency script as CI and installs exactly install-deps.sh --runtime,
# the units pass systemd-analyze verify (skipped where it is missing).
add_test(NAME deploy_files_test
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy_files_test.py ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(deploy_files_test PROPERTIES LABELS "deploy" TIMEOUT 120 SKIP_RETURN_CODE 77)

# Builds the .deb from this build tree, installs it with dpkg, runs the
# installed binaries on loopback, probes them, purges the package.
# Skips (77) unless root with dpkg and cpack available.
add_test(NAME deb_install_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/deb_install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
set_tests_properties(deb_install_test PROPERTIES LABELS "deb;deploy" TIMEOUT 900 SKIP_RETURN_CODE 77
  RUN_SERIAL TRUE)
