# locomem_security: TLS credentials, API-token access control, rate limits and
# secret handling shared by every locomem server (gRPC and REST) and client.
find_package(OpenSSL REQUIRED)

add_library(locomem_security STATIC
  src/secrets.cc
  src/token_store.cc
  src/capability.cc
  src/access_policy.cc
  src/rate_limiter.cc
  src/tls.cc
  src/peer_identity.cc
  src/security_config.cc
  src/server_security.cc
  src/grpc_auth_processor.cc
  src/http_admission.cc
  src/http_connection_guard.cc)
target_include_directories(locomem_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_security
  PUBLIC locomem_common locomem_transport_status gRPC::grpc++ PkgConfig::HTTPLIB yaml-cpp
  PRIVATE OpenSSL::SSL OpenSSL::Crypto spdlog::spdlog Threads::Threads)
set_target_properties(locomem_security PROPERTIES POSITION_INDEPENDENT_CODE ON)
locomem_target_defaults(locomem_security)
