# libFuzzer targets (docs/RELIABILITY.md, "Bad input, fuzzing, sanitizers").
# Configure with clang: CC=clang CXX=clang++ cmake -DLOCOMEM_FUZZ=ON ...
# (scripts/fuzz.sh does it). Each target compiles the parsing sources it
# fuzzes itself, with -fsanitize=fuzzer,address,undefined, so that exactly the
# code under test is coverage-instrumented; the libraries it links (proto,
# common, OpenCV) are plain.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LOCOMEM_FUZZ needs clang with libFuzzer (CC=clang CXX=clang++; Debian: clang, libclang-rt-dev)")
endif()

set(LOCOMEM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(LOCOMEM_ROOT ${CMAKE_SOURCE_DIR})

function(locomem_fuzz_target name)
  cmake_parse_arguments(F "" "" "SOURCES;INCLUDES;LIBS" ${ARGN})
  add_executable(${name} ${name}.cc ${F_SOURCES})
  target_include_directories(${name} PRIVATE ${F_INCLUDES})
  target_compile_options(${name} PRIVATE ${LOCOMEM_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${LOCOMEM_FUZZ_FLAGS})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  locomem_target_defaults(${name})
endfunction()

# (a) The REST request parsers of locomem-prediction (JSON, multipart fields, base64, timestamps).
locomem_fuzz_target(fuzz_rest_request
  SOURCES ${LOCOMEM_ROOT}/services/prediction/src/transport/rest_request.cc ${LOCOMEM_ROOT}/services/prediction/src/transport/rest_values.cc
  INCLUDES ${LOCOMEM_ROOT}/services/prediction/include
  LIBS locomem_proto locomem_common nlohmann_json::nlohmann_json)

# (b) The LLM reply parser and validator (perception JSON + ValidatePerception).
locomem_fuzz_target(fuzz_perception_reply
  SOURCES ${LOCOMEM_ROOT}/agent/src/perception.cc ${LOCOMEM_ROOT}/agent/src/text_util.cc
  INCLUDES ${LOCOMEM_ROOT}/agent/include ${LOCOMEM_ROOT}/agent/src
  LIBS locomem_common nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(fuzz_perception_reply SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# (c) The frame decoder (header probe, limits, 3x3 split).
locomem_fuzz_target(fuzz_frames
  SOURCES ${LOCOMEM_ROOT}/agent/src/frames.cc
  INCLUDES ${LOCOMEM_ROOT}/agent/include
  LIBS locomem_common ${OpenCV_LIBS})
target_include_directories(fuzz_frames SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Writes the synthetic seed corpora (no dataset content): locomem_fuzz_seeds <out dir>.
add_executable(locomem_fuzz_seeds make_seeds.cc)
target_link_libraries(locomem_fuzz_seeds PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(locomem_fuzz_seeds SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_fuzz_seeds)
