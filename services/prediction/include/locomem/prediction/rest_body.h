// Request bodies of the REST gateway: the Content-Type check and a bounded
// read through httplib's ContentReader, so that a body over the limit is
// refused after `max_bytes` whatever its framing (Content-Length or chunked)
// instead of being read whole first.
#pragma once

#include <httplib.h>

#include <string>
#include <string_view>
#include <vector>

#include "locomem/prediction/rest_request.h"
#include "locomem/status.h"

namespace locomem::prediction {

enum class BodyKind { kJson, kMultipart };

/// The body's kind from its Content-Type, case-insensitively:
/// `application/json` (the only parameter allowed is charset=utf-8) or, when
/// `multipart_allowed`, `multipart/form-data` (its boundary is checked when
/// the body is split). Anything else,
/// a missing type included, is INVALID_ARGUMENT with a message naming the
/// accepted types (the gateway answers it with 415).
Result<BodyKind> ClassifyContentType(std::string_view content_type, bool multipart_allowed);

struct RestBody {
  std::string json;             ///< BodyKind::kJson
  std::vector<FormPart> parts;  ///< BodyKind::kMultipart, in order
};

/// Reads the body as `kind`, keeping at most `max_bytes` (content of all
/// parts for multipart). PAYLOAD_TOO_LARGE (413) as soon as more arrives or
/// the declared length is larger; INVALID_ARGUMENT for a multipart body that
/// does not split, or a transfer that broke off. When `keep` is false the
/// bytes are read and dropped (a body that is refused anyway).
Result<RestBody> ReadRestBody(const httplib::Request& req, const httplib::Response& res,
                              const httplib::ContentReader& reader, BodyKind kind, std::size_t max_bytes,
                              bool keep = true);

}  // namespace locomem::prediction
