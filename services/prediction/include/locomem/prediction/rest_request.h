// Translation of REST request bodies into the gRPC request messages, so that
// the REST gateway and the gRPC service call the same logic with the same
// inputs. Pure functions (no I/O), thread-safe.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/status.h"
#include "locomem/v1/prediction.pb.h"

namespace locomem::prediction {

/// Values the gateway fills in when the body leaves them out.
struct RestDefaults {
  double now = 0.0;  ///< Unix seconds; used when no timestamp is given
};

/// POST /v1/predict with `Content-Type: application/json`:
/// {"session_id", "command" and/or "audio" (base64 WAV or Ogg/Opus), "timestamp"
/// (number of seconds, or a string of seconds or RFC 3339), "grid": base64 | "frames": [nine base64],
/// optional "event_id", "condition", "backend", "namespace", "disable_guard",
/// "wait_for_llm", "true_mode", "replay"}. camelCase spellings are accepted too.
/// `session_id` is required (as over gRPC): requests of different workers
/// must never share a session's memory and guard history.
/// Unknown fields, wrong types and bad base64 are INVALID_ARGUMENT naming the field.
Result<v1::PredictRequest> ParsePredictJson(std::string_view body, const RestDefaults& defaults);

/// One part of a multipart/form-data body.
struct FormPart {
  std::string name;
  std::string content;
};

/// POST /v1/predict with `multipart/form-data`: a `grid` file, or nine frame
/// files named frame1..frame9 or nine repeated `frames` parts (in order), an
/// optional `audio` file (the spoken command), plus the same text fields as the JSON form.
Result<v1::PredictRequest> ParsePredictForm(const std::vector<FormPart>& parts, const RestDefaults& defaults);

/// POST /v1/feedback: {"event_id", "confirmed_mode" (enum name such as
/// "STAIR_ASCENSION" or display name such as "Stair Ascension"), optional "session_id"}.
Result<v1::FeedbackRequest> ParseFeedbackJson(std::string_view body);

/// Parses a condition name with the one name table (locomem/condition.h:
/// "nomem", "stm", "stm+ltm" and aliases such as the enum names "STM_LTM"),
/// plus "CONDITION_UNSPECIFIED" (the deployment's condition). An unknown name
/// is INVALID_ARGUMENT listing the accepted names.
Result<v1::Condition> ParseConditionName(std::string_view text);

}  // namespace locomem::prediction
