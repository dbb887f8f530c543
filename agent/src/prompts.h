// The LLM prompts (private header). Texts live in agent/prompts/<version>/
// and are compiled in (see prompts/embed_prompts.cmake); this file fills
// their {placeholders}.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "locomem/agent/event.h"
#include "locomem/agent/perception_backend.h"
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
/// One line per remembered place (PerceptionContext::place_memories): its
/// mode, how that mode is known (confirmed, self-labelled, predicted; guard
/// overrides are not shown: they are not what the worker did), the frames'
/// set similarity and the summary; "(none)" when empty.
std::string PlaceContextText(const std::vector<LtmHit>& places);
/// The initial perception as shown to the refinement call.
std::string InitialText(const Perception& p);

/// The perception request: command, STM context and remembered places.
std::string PerceiveUser(std::string_view version, const Event& event, const PerceptionContext& ctx);
/// The refinement request: the perception's inputs plus the retrieved events
/// and the initial perception.
std::string RefineUser(std::string_view version, const Event& event, const PerceptionContext& ctx,
                       const std::vector<LtmHit>& ltm, const Perception& initial);
std::string Repair(std::string_view version, std::string_view error);

}  // namespace locomem::agent::prompts
