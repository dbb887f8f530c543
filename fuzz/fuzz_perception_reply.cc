// Fuzz target (b): the LLM reply parser and validator. Any accepted reply
// must pass ValidatePerception, and must survive a serialise/parse round trip
// with the same mode and scores (what the cascade and the CLI rely on).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "locomem/agent/perception_backend.h"
#include "locomem/agent/perception_json.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto parsed = locomem::agent::ParsePerceptionJson(text);
  if (!parsed.ok()) {
    if (parsed.status().code() != locomem::StatusCode::kInvalidArgument) std::abort();
    return 0;
  }
  if (!locomem::agent::ValidatePerception(*parsed).ok()) std::abort();
  const auto again = locomem::agent::ParsePerceptionJson(locomem::agent::SerializePerception(*parsed));
  if (!again.ok() || again->mode != parsed->mode || again->scores.confidence != parsed->scores.confidence ||
      again->secondary_objects.size() != parsed->secondary_objects.size())
    std::abort();
  return 0;
}
