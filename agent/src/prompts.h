// The LLM prompts (private header). Texts live in agent/prompts/<version>/
// and are compiled in (see prompts/embed_prompts.cmake); this file fills
// their {placeholders}.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "locomem/agent/event.h"
#include "locomem/types.h"

namespace locomem::agent::prompts {

inline constexpr std::string_view kDefaultVersion = "v1";

/// Raw text of "<version>/<name>" (e.g. "v1/system"); empty when unknown.
std::string_view PromptText(std::string_view key);
/// True when the version has all four prompt files.
bool HasVersion(std::string_view version);

std::string System(std::string_view version);
/// One line per STM entry, most recent first; "(none)" when empty.
std::string StmContextText(const StmContext& stm);
/// One line per hit with mode, scores, composite and summary; "(none)" when empty.
std::string LtmContextText(const std::vector<LtmHit>& hits);
/// The initial perception as shown to the refinement call.
std::string InitialText(const Perception& p);

std::string PerceiveUser(std::string_view version, const Event& event, const StmContext& stm);
std::string RefineUser(std::string_view version, const Event& event, const StmContext& stm,
                       const std::vector<LtmHit>& ltm, const Perception& initial);
std::string Repair(std::string_view version, std::string_view error);

}  // namespace locomem::agent::prompts
