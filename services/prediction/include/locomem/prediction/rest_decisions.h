// REST forms of the decision record access (GET /v1/decisions,
// GET /v1/decisions/{event_id}; docs/DECISIONS.md, "Access"): query
// parameters in, JSON out.
//
// Thread safety: pure functions.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/prediction/decision_access.h"
#include "locomem/status.h"

namespace locomem::prediction {

/// The query parameters of a request (httplib's Request::params).
using QueryParams = std::multimap<std::string, std::string>;

/// GET /v1/decisions: namespace, session_id, from, to (seconds or RFC 3339),
/// mode (name, abbreviation or number 1-12), needs_confirmation (true|false),
/// page_token, page_size. An empty value is the parameter left out. An
/// unknown or repeated parameter, or a value that does not parse, is
/// INVALID_ARGUMENT naming it.
Result<DecisionListRequest> ParseDecisionListQuery(const QueryParams& params);

/// GET /v1/decisions/{event_id}: the namespace parameter only ("" = default).
Result<std::string> ParseDecisionGetQuery(const QueryParams& params);

/// One record as JSON: every field of its body, with prev_sha256 and
/// record_sha256 (a line of `locomem decisions export --format jsonl`), and
/// with `feedback` (not null) a "feedback" list beside them: the confirmed
/// modes linked to the event's records, oldest first.
std::string DecisionRecordJson(const memory::DecisionRecord& record,
                               const std::vector<memory::DecisionFeedback>* feedback = nullptr);

/// {"decisions": [records as DecisionRecordJson], "next_page_token": "..."}.
std::string DecisionPageJson(const DecisionListPage& page);

}  // namespace locomem::prediction
