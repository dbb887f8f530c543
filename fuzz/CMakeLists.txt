# Fuzz targets (docs/RELIABILITY.md, "Bad input, fuzzing, sanitizers").
#
# With -DLOCOMEM_FUZZ=ON and clang (CC=clang CXX=clang++; scripts/fuzz.sh does
# it) they are libFuzzer binaries: each compiles the parsing sources it fuzzes
# itself, with -fsanitize=fuzzer,address,undefined, so that exactly the code
# under test is coverage-instrumented; the libraries it links (proto, common,
# OpenCV) are plain.
#
# In every other build they are compiled with replay_main.cc instead of
# libFuzzer, and ctest replays the synthetic seed corpora through them
# (label fuzz): the targets cannot rot, and what the seeds cover stays fixed.
if(LOCOMEM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LOCOMEM_FUZZ needs clang with libFuzzer (CC=clang CXX=clang++; Debian: clang, libclang-rt-dev)")
endif()

set(LOCOMEM_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
set(LOCOMEM_ROOT ${CMAKE_SOURCE_DIR})
set(LOCOMEM_FUZZ_SEEDS ${CMAKE_CURRENT_BINARY_DIR}/seeds)

# name: the target; CORPUS: its seed folder (make_seeds.cc).
function(locomem_fuzz_target name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;INCLUDES;LIBS" ${ARGN})
  if(LOCOMEM_FUZZ)
    add_executable(${name} ${name}.cc ${F_SOURCES})
    target_compile_options(${name} PRIVATE ${LOCOMEM_FUZZ_FLAGS})
    target_link_options(${name} PRIVATE ${LOCOMEM_FUZZ_FLAGS})
  else()
    add_executable(${name} ${name}.cc replay_main.cc ${F_SOURCES})
    if(LOCOMEM_BUILD_TESTS)
      add_test(NAME Fuzz.${name}ReplaysItsSeeds COMMAND ${name} ${LOCOMEM_FUZZ_SEEDS}/${F_CORPUS})
      set_tests_properties(Fuzz.${name}ReplaysItsSeeds PROPERTIES LABELS fuzz FIXTURES_REQUIRED fuzz_seeds)
    endif()
  endif()
  target_include_directories(${name} PRIVATE ${F_INCLUDES})
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  locomem_target_defaults(${name})
endfunction()

# (a) The REST request parsers of locomem-prediction (JSON, multipart fields, base64, timestamps).
locomem_fuzz_target(fuzz_rest_request CORPUS rest_request
  SOURCES ${LOCOMEM_ROOT}/services/prediction/src/transport/rest_request.cc ${LOCOMEM_ROOT}/services/prediction/src/transport/rest_values.cc
  INCLUDES ${LOCOMEM_ROOT}/services/prediction/include
  LIBS locomem_proto locomem_common locomem_result_convert nlohmann_json::nlohmann_json)

# (b) The LLM reply parser and validator (perception JSON + ValidatePerception).
locomem_fuzz_target(fuzz_perception_reply CORPUS perception_reply
  SOURCES ${LOCOMEM_ROOT}/agent/src/perception.cc ${LOCOMEM_ROOT}/agent/src/text_util.cc
  INCLUDES ${LOCOMEM_ROOT}/agent/include ${LOCOMEM_ROOT}/agent/src
  LIBS locomem_common locomem_memory_interface nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(fuzz_perception_reply SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# (c) The frame decoder (header probe, limits, libjpeg decode, 3x3 split).
locomem_fuzz_target(fuzz_frames CORPUS frames
  SOURCES ${LOCOMEM_ROOT}/agent/src/frames.cc ${LOCOMEM_ROOT}/agent/src/jpeg_decoder.cc
  INCLUDES ${LOCOMEM_ROOT}/agent/include
  LIBS locomem_common locomem_memory_interface JPEG::JPEG ${OpenCV_LIBS})
target_include_directories(fuzz_frames SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# Writes the synthetic seed corpora (no dataset content): locomem_fuzz_seeds <out dir>.
add_executable(locomem_fuzz_seeds make_seeds.cc)
target_link_libraries(locomem_fuzz_seeds PRIVATE ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(locomem_fuzz_seeds SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
locomem_target_defaults(locomem_fuzz_seeds)
if(NOT LOCOMEM_FUZZ AND LOCOMEM_BUILD_TESTS)
  add_test(NAME Fuzz.SeedsAreWritten COMMAND locomem_fuzz_seeds ${LOCOMEM_FUZZ_SEEDS})
  set_tests_properties(Fuzz.SeedsAreWritten PROPERTIES LABELS fuzz FIXTURES_SETUP fuzz_seeds)
endif()
