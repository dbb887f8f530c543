cmake_minimum_required(VERSION 3.25)
project(locomem VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(LOCOMEM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LOCOMEM_TSAN "Build with ThreadSanitizer" OFF)
option(LOCOMEM_WERROR "Treat warnings as errors" OFF)
option(LOCOMEM_BUILD_TESTS "Build the tests" ON)
option(LOCOMEM_BUILD_BENCH "Build the Google Benchmark benchmarks" ON)
option(LOCOMEM_FUZZ "Build the fuzz targets as libFuzzer binaries (needs clang); otherwise they replay their seeds under ctest" OFF)

# Rebuilds of a fresh checkout reuse earlier compilations when ccache is
# installed (the launcher can still be chosen with -DCMAKE_CXX_COMPILER_LAUNCHER).
find_program(LOCOMEM_CCACHE ccache)
if(LOCOMEM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LOCOMEM_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${LOCOMEM_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(LocomemWarnings)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video objdetect)
# libjpeg(-turbo): the frames' JPEG decode (agent/src/jpeg_decoder.h).
find_package(JPEG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CURL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(prometheus-cpp CONFIG REQUIRED)
find_package(SQLite3 REQUIRED)
# PostgreSQL client library: the `ltm.store: postgres` system of record.
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# Spoken commands: Ogg/Opus decoding and the embedded recogniser (docs/SPEECH.md).
pkg_check_modules(OPUSFILE REQUIRED IMPORTED_TARGET opusfile)
# Debian's pocketsphinx.pc names /usr/include/sphinxbase, which the packages
# do not create (the headers are under the multiarch directory): keep only the
# include directories that exist.
pkg_check_modules(POCKETSPHINX REQUIRED pocketsphinx)
set(POCKETSPHINX_EXISTING_INCLUDE_DIRS "")
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(EXISTS ${dir})
    list(APPEND POCKETSPHINX_EXISTING_INCLUDE_DIRS ${dir})
  endif()
endforeach()
add_library(locomem_pocketsphinx INTERFACE)
target_include_directories(locomem_pocketsphinx SYSTEM INTERFACE ${POCKETSPHINX_EXISTING_INCLUDE_DIRS})
target_link_libraries(locomem_pocketsphinx INTERFACE ${POCKETSPHINX_LINK_LIBRARIES})
# Noise suppression before the embedded recogniser: WebRTC's audio processing
# module (Debian libwebrtc-audio-processing-dev, API 0.3).
pkg_check_modules(WEBRTC_APM REQUIRED IMPORTED_TARGET webrtc-audio-processing)
find_path(HNSWLIB_INCLUDE_DIR hnswlib/hnswlib.h REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_subdirectory(proto)
add_subdirectory(common)
add_subdirectory(memory_store)
add_subdirectory(agent)
add_subdirectory(synth)
add_subdirectory(services)
add_subdirectory(clients)
add_subdirectory(tools/local-dev)

if(LOCOMEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(LOCOMEM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
# Always: libFuzzer binaries with LOCOMEM_FUZZ, seed-replay tests otherwise.
add_subdirectory(fuzz)

include(LocomemPackaging OPTIONAL)
