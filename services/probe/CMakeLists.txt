# locomem-probe: health probe for containers, systemd and Kubernetes exec probes.
add_executable(locomem-probe main.cc probe.cc)
target_include_directories(locomem-probe PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(locomem-probe PRIVATE locomem_security locomem_transport_status locomem_proto)
locomem_target_defaults(locomem-probe)
install(TARGETS locomem-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
