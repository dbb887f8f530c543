// Fuzz target (a): the REST request parsers of locomem-prediction.
// The first byte picks the parser; the rest is its input. Properties checked
// beyond "never crashes": a parsed predict request has exactly one image
// source, and base64 decoding round-trips through the encoder.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/prediction/rest_request.h"
#include "locomem/prediction/rest_values.h"
#include "locomem/text.h"

namespace {

using namespace locomem::prediction;

void Check(bool ok) {
  if (!ok) std::abort();
}

void CheckPredict(const locomem::Result<locomem::v1::PredictRequest>& r) {
  if (!r.ok()) {
    Check(r.status().code() == locomem::StatusCode::kInvalidArgument);
    Check(!r.status().message().empty());
    return;
  }
  Check(r->grid().empty() != (r->frames_size() == 0));
}

// Multipart parts from the fuzz input: parts separated by '\n', name and content by '='.
std::vector<FormPart> Parts(std::string_view s) {
  std::vector<FormPart> parts;
  while (!s.empty() && parts.size() < 64) {
    const auto end = s.find('\n');
    std::string_view part = s.substr(0, end);
    const auto eq = part.find('=');
    parts.push_back({std::string(part.substr(0, eq)),
                     eq == std::string_view::npos ? "" : std::string(part.substr(eq + 1))});
    if (end == std::string_view::npos) break;
    s.remove_prefix(end + 1);
  }
  return parts;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  RestDefaults defaults;
  defaults.now = 1.0e9;
  switch (data[0] % 6) {
    case 0:
      CheckPredict(ParsePredictJson(input, defaults));
      break;
    case 1: {
      const auto r = ParseFeedbackJson(input);
      if (r.ok())
        Check(!r->event_id().empty() && r->confirmed_mode() != locomem::v1::LOCOMOTION_MODE_UNSPECIFIED);
      break;
    }
    case 2:
      CheckPredict(ParsePredictForm(Parts(input), defaults));
      break;
    case 3: {
      const auto decoded = DecodeBase64(input, "grid");
      if (decoded.ok()) {
        const auto again = DecodeBase64(locomem::text::Base64Encode(*decoded), "grid");
        Check(again.ok() && *again == *decoded);
      }
      break;
    }
    case 4: {
      const auto t = ParseTimestampText(input, "timestamp");
      if (t.ok()) Check(*t >= 0.0 && *t == *t);
      break;
    }
    default:
      (void)ParseConditionName(input);
      break;
  }
  return 0;
}
