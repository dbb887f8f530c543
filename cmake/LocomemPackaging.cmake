# Install layout and the Debian package (CPack DEB).
#
#   cmake --install build --prefix /usr   (or DESTDIR=/stage cmake --install build --prefix /usr)
#     <prefix>/bin/locomem-*                      binaries (install rules in each target's CMakeLists)
#     /etc/locomem/{memory,prediction}.yaml       default configs (<prefix>/etc/locomem unless prefix is /usr)
#     /etc/default/locomem                        environment file of the systemd units
#     <prefix>/lib/systemd/system/locomem-*.service
#     <prefix>/share/doc/locomem/                 README, DEPLOYMENT.md, SECURITY.md, ...
#   cpack --config build/CPackConfig.cmake -G DEB  ->  locomem_<version>_amd64.deb
#
# The .deb's Depends are the runtime packages of deploy/install-deps.sh
# (the same list the container runtime stage installs).

set(LOCOMEM_DEPLOY_DIR ${CMAKE_SOURCE_DIR}/deploy)

# Configs live in /etc for a /usr install (FHS, Debian), in <prefix>/etc
# otherwise. Decided at install time because CPack installs with its own
# prefix (/usr) into a staging DESTDIR.
set(LOCOMEM_CONFIG_FILES "")
foreach(cfg memory prediction)
  if(EXISTS ${CMAKE_SOURCE_DIR}/config/${cfg}.yaml)
    list(APPEND LOCOMEM_CONFIG_FILES ${CMAKE_SOURCE_DIR}/config/${cfg}.yaml)
  endif()
endforeach()
install(CODE "
  if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
    set(_locomem_etc \"/etc\")
  else()
    set(_locomem_etc \"\${CMAKE_INSTALL_PREFIX}/etc\")
  endif()
  file(INSTALL DESTINATION \"\${_locomem_etc}/locomem\" TYPE FILE
       PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
       FILES ${LOCOMEM_CONFIG_FILES})
  file(INSTALL DESTINATION \"\${_locomem_etc}/default\" TYPE FILE
       PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ
       FILES \"${LOCOMEM_DEPLOY_DIR}/locomem.env\" RENAME locomem)
")
install(FILES ${LOCOMEM_DEPLOY_DIR}/systemd/locomem-memory.service ${LOCOMEM_DEPLOY_DIR}/systemd/locomem-prediction.service
        DESTINATION lib/systemd/system)
set(LOCOMEM_DOC_FILES "")
foreach(doc README.md docs/DEPLOYMENT.md docs/SECURITY.md docs/MEMORY.md docs/API.md)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${doc})
    list(APPEND LOCOMEM_DOC_FILES ${CMAKE_SOURCE_DIR}/${doc})
  endif()
endforeach()
install(FILES ${LOCOMEM_DOC_FILES} DESTINATION ${CMAKE_INSTALL_DOCDIR})

# --- CPack DEB -------------------------------------------------------------
execute_process(COMMAND bash ${LOCOMEM_DEPLOY_DIR}/install-deps.sh --list-runtime
                OUTPUT_VARIABLE _locomem_runtime_pkgs OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE _locomem_list_rc)
if(NOT _locomem_list_rc EQUAL 0)
  message(FATAL_ERROR "deploy/install-deps.sh --list-runtime failed (${_locomem_list_rc})")
endif()
string(REPLACE "\n" ", " LOCOMEM_DEB_DEPENDS "${_locomem_runtime_pkgs}")

# conffiles: every file the package puts under /etc (dpkg keeps local edits).
set(LOCOMEM_DEB_CONTROL_DIR ${CMAKE_BINARY_DIR}/deb-control)
file(MAKE_DIRECTORY ${LOCOMEM_DEB_CONTROL_DIR})
set(_conffiles "/etc/default/locomem\n")
foreach(cfg ${LOCOMEM_CONFIG_FILES})
  get_filename_component(_name ${cfg} NAME)
  string(APPEND _conffiles "/etc/locomem/${_name}\n")
endforeach()
file(WRITE ${LOCOMEM_DEB_CONTROL_DIR}/conffiles "${_conffiles}")
foreach(script postinst prerm postrm)
  configure_file(${LOCOMEM_DEPLOY_DIR}/debian/${script} ${LOCOMEM_DEB_CONTROL_DIR}/${script} COPYONLY
                 FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()

set(CPACK_PACKAGE_NAME locomem)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "locomem")
set(CPACK_PACKAGE_CONTACT "locomem maintainers <locomem@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Locomotion-mode prediction with short- and long-term memory (gRPC/REST services)")
set(CPACK_PACKAGE_DESCRIPTION
    "locomem predicts a construction worker's locomotion mode from a spoken command and\nfield-of-view frames, with per-session short-term memory and a durable long-term vector\nmemory. Ships locomem-memory, locomem-prediction, the locomem CLI, locomem-probe and\nhardened systemd units.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)  # the prefix CPack installs with when CPACK_SET_DESTDIR is ON
set(CPACK_SET_DESTDIR ON)  # absolute /etc destinations land in the staging tree
set(CPACK_STRIP_FILES ON)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # locomem_<version>_amd64.deb
set(CPACK_DEBIAN_PACKAGE_ARCHITECTURE amd64)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "${LOCOMEM_DEB_DEPENDS}")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${LOCOMEM_DEB_CONTROL_DIR}/conffiles ${LOCOMEM_DEB_CONTROL_DIR}/postinst
    ${LOCOMEM_DEB_CONTROL_DIR}/prerm ${LOCOMEM_DEB_CONTROL_DIR}/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
