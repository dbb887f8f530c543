# locomem_rest: what every locomem REST listener shares - the one writer of
# error responses (HTTP code, JSON body, X-Locomem-Status) and the guard that
# admits requests through locomem_security's decisions and writes refusals.
# Security decides; this library speaks HTTP.
add_library(locomem_rest STATIC src/http_error.cc src/http_guard.cc)
target_include_directories(locomem_rest PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(locomem_rest PUBLIC locomem_security locomem_transport_status PkgConfig::HTTPLIB)
set_target_properties(locomem_rest PROPERTIES POSITION_INDEPENDENT_CODE ON)
locomem_target_defaults(locomem_rest)
