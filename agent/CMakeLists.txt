# locomem_agent: the per-event pipeline of docs/METHOD.md as a plain library
# (frames, perception contract, backends, embedders, safety guard, pipeline).
# The local offline backend (src/local) and the cascade (src/cascade) compile
# into the same library.
file(GLOB LOCOMEM_AGENT_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/local/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/cascade/*.cc
  ${CMAKE_CURRENT_SOURCE_DIR}/src/speech/*.cc)

# Prompts live as versioned text files under prompts/; they are compiled into
# the library (no runtime file lookup) by a generated source file.
file(GLOB LOCOMEM_PROMPT_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/prompts/v*/*.txt)
set(LOCOMEM_PROMPTS_CC ${CMAKE_CURRENT_BINARY_DIR}/generated/prompt_texts.cc)
add_custom_command(
  OUTPUT ${LOCOMEM_PROMPTS_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LOCOMEM_PROMPTS_CC} -DPROMPT_DIR=${CMAKE_CURRENT_SOURCE_DIR}/prompts
          -P ${CMAKE_CURRENT_SOURCE_DIR}/prompts/embed_prompts.cmake
  DEPENDS ${LOCOMEM_PROMPT_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/prompts/embed_prompts.cmake
  COMMENT "Embedding agent prompts")

# WordNet (Debian wordnet-dev: wn.h and libwordnet, no pkg-config file) maps
# the words of a spoken command to the local backend's concept classes.
find_path(WORDNET_INCLUDE_DIR wn.h REQUIRED)
find_library(WORDNET_LIBRARY NAMES wordnet REQUIRED)

add_library(locomem_agent STATIC ${LOCOMEM_AGENT_SOURCES} ${LOCOMEM_PROMPTS_CC})
target_include_directories(locomem_agent
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(locomem_agent
  PUBLIC locomem_common locomem_memory_interface ${OpenCV_LIBS} nlohmann_json::nlohmann_json yaml-cpp Eigen3::Eigen
  PRIVATE CURL::libcurl JPEG::JPEG spdlog::spdlog Threads::Threads ${WORDNET_LIBRARY} PkgConfig::OPUSFILE
          locomem_pocketsphinx PkgConfig::WEBRTC_APM)
target_include_directories(locomem_agent SYSTEM PRIVATE ${WORDNET_INCLUDE_DIR})
target_include_directories(locomem_agent SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
set_target_properties(locomem_agent PROPERTIES POSITION_INDEPENDENT_CODE ON)
locomem_target_defaults(locomem_agent)
