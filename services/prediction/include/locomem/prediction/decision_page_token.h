// The page tokens of the decision record lists (REST `page_token`, gRPC
// ListDecisionsRequest.page_token).
//
// A token is opaque to clients: URL-safe base64 of a version byte, the last
// sequence number of the page it follows, and a digest binding it to the
// list's filters (namespace, session, time range, mode, needs_confirmation,
// and the principal a gateway's list is limited to). A token that does not
// decode, or that was made for other filters, is INVALID_ARGUMENT: a caller
// cannot resume someone else's list or page through a forged position. The
// digest is not a secret: a token made by hand still only lists what its
// caller may see.
//
// Thread safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "locomem/memory/decision.h"
#include "locomem/status.h"

namespace locomem::prediction {

/// The token of the page after `after_seq` for the filters of `query`
/// (its after_seq and limit are ignored).
std::string EncodeDecisionPageToken(std::int64_t after_seq, const memory::DecisionQuery& query);

/// The sequence number `token` resumes after, when it was made for the
/// filters of `query`; INVALID_ARGUMENT naming page_token otherwise.
Result<std::int64_t> DecodeDecisionPageToken(std::string_view token, const memory::DecisionQuery& query);

}  // namespace locomem::prediction
