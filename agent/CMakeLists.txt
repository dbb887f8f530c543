# The agent of docs/METHOD.md as layered libraries, each linking only what it
# needs (no cycles; a layer links the ones below it):
#
#   locomem_agent         the facade: agent::Agent, AgentConfig and its
#     |  |  |             parsing, the factories (agent.cc, agent_config.cc,
#     |  |  |             agent_factory.cc, agent_replay.cc); the one way in
#     |  |  |             for clients and services
#     |  |  locomem_agent_speech   audio decoding, noise suppression and the
#     |  |  |                      recognisers (src/speech): PocketSphinx,
#     |  |  |                      WebRTC's noise suppressor and opusfile are
#     |  |  |                      linked here only
#     |  locomem_agent_local       the local offline backend (src/local): WordNet
#     |  |                         (speech uses its construction idioms)
#     locomem_agent_core   frames (libjpeg), events, the perception contract, embedders,
#                          the openai backend and its prompts, the fallback,
#                          safety guard, pipeline and cascade (src/*.cc,
#                          src/cascade); the fusion model's data type
#                          (src/local/fusion_model.cc: the pipeline caches a
#                          namespace's model for the backend) and what a heard
#                          command does to a perception (src/speech/heard_perception.cc)
set(LOCOMEM_AGENT_FACADE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/agent.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/agent_config.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/agent_factory.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/agent_replay.cc)
set(LOCOMEM_AGENT_CORE_FROM_PARTS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/local/fusion_model.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/speech/heard_perception.cc)
file(GLOB LOCOMEM_AGENT_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cascade/*.cc)
list(REMOVE_ITEM LOCOMEM_AGENT_CORE_SOURCES ${LOCOMEM_AGENT_FACADE_SOURCES})
file(GLOB LOCOMEM_AGENT_LOCAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/local/*.cc)
file(GLOB LOCOMEM_AGENT_SPEECH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/speech/*.cc)
list(REMOVE_ITEM LOCOMEM_AGENT_LOCAL_SOURCES ${LOCOMEM_AGENT_CORE_FROM_PARTS})
list(REMOVE_ITEM LOCOMEM_AGENT_SPEECH_SOURCES ${LOCOMEM_AGENT_CORE_FROM_PARTS})

# Prompts live as versioned text files under prompts/; they are compiled into
# the core library (no runtime file lookup) by a generated source file.
file(GLOB LOCOMEM_PROMPT_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prompts/v*/*.txt)
set(LOCOMEM_PROMPTS_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/prompt_texts.cc)
add_custom_command(
  OUTPUT ${LOCOMEM_PROMPTS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LOCOMEM_PROMPTS_CC} -DPROMPT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/prompts
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prompts/embed_prompts.cmake
  DEPENDS ${LOCOMEM_PROMPT_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/prompts/embed_prompts.cmake
  COMMENT "Embedding agent prompts")

# One layer of the agent: the public headers, the private ones of src/.
function(locomem_agent_layer target)
  target_include_directories(${target}
    PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_include_directories(${target} SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  locomem_target_defaults(${target})
endfunction()

add_library(locomem_agent_core STATIC ${LOCOMEM_AGENT_CORE_SOURCES} ${LOCOMEM_AGENT_CORE_FROM_PARTS}
                                      ${LOCOMEM_PROMPTS_CC})
target_link_libraries(locomem_agent_core
  PUBLIC locomem_common locomem_memory_interface ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen
  PRIVATE CURL::libcurl JPEG::JPEG spdlog::spdlog Threads::Threads)
locomem_agent_layer(locomem_agent_core)

# WordNet (Debian wordnet-dev: wn.h and libwordnet, no pkg-config file) maps
# the words of a spoken command to the local backend's concept classes.
find_path(WORDNET_INCLUDE_DIR wn.h REQUIRED)
find_library(WORDNET_LIBRARY NAMES wordnet REQUIRED)
add_library(locomem_agent_local STATIC ${LOCOMEM_AGENT_LOCAL_SOURCES})
target_link_libraries(locomem_agent_local PUBLIC locomem_agent_core PRIVATE spdlog::spdlog ${WORDNET_LIBRARY})
target_include_directories(locomem_agent_local SYSTEM PRIVATE ${WORDNET_INCLUDE_DIR})
locomem_agent_layer(locomem_agent_local)

add_library(locomem_agent_speech STATIC ${LOCOMEM_AGENT_SPEECH_SOURCES})
target_link_libraries(locomem_agent_speech
  PUBLIC locomem_agent_core
  PRIVATE locomem_agent_local spdlog::spdlog Threads::Threads PkgConfig::OPUSFILE locomem_pocketsphinx
          PkgConfig::WEBRTC_APM)
locomem_agent_layer(locomem_agent_speech)

add_library(locomem_agent STATIC ${LOCOMEM_AGENT_FACADE_SOURCES})
target_link_libraries(locomem_agent
  PUBLIC locomem_agent_core locomem_agent_local locomem_agent_speech
  PRIVATE spdlog::spdlog)
locomem_agent_layer(locomem_agent)
