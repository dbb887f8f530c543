# Helpers shared by tests: free loopback ports, launching the real binaries,
# the fake OpenAI-compatible server, synthetic frames.
file(GLOB LOCOMEM_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# libopus + libogg encode the Ogg/Opus test utterances (opus_writer.h).
pkg_check_modules(OGG_OPUS REQUIRED IMPORTED_TARGET ogg opus)
add_library(locomem_test_support STATIC ${LOCOMEM_TEST_SUPPORT_SOURCES})
target_include_directories(locomem_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(locomem_test_support PUBLIC locomem_common locomem_proto GTest::gtest
  PkgConfig::HTTPLIB nlohmann_json::nlohmann_json ${OpenCV_LIBS} Threads::Threads PkgConfig::OGG_OPUS
  PkgConfig::LIBPQ)
target_compile_definitions(locomem_test_support PUBLIC
  LOCOMEM_BINARY_DIR="${CMAKE_BINARY_DIR}" LOCOMEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
