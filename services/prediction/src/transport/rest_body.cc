#include "locomem/prediction/rest_body.h"

#include <algorithm>
#include <cctype>

#include "locomem/text.h"

namespace locomem::prediction {
namespace {

using locomem::text::AsciiLower;
using locomem::text::Trim;

Status Unsupported(std::string_view content_type, bool multipart_allowed, std::string_view why) {
  const std::string accepted =
      multipart_allowed ? "application/json or multipart/form-data" : "application/json";
  return UnsupportedMediaType("unsupported Content-Type '" + std::string(content_type.substr(0, 100)) + "'" +
                              std::string(why) + ": send " + accepted);
}

}  // namespace

Result<BodyKind> ClassifyContentType(std::string_view content_type, bool multipart_allowed) {
  if (Trim(content_type).empty()) return Unsupported("", multipart_allowed, " (none given)");
  const std::size_t semi = content_type.find(';');
  const std::string media = AsciiLower(Trim(content_type.substr(0, semi)));
  std::string_view params =
      semi == std::string_view::npos ? std::string_view() : content_type.substr(semi + 1);
  // A missing or wrong boundary is a malformed body (400), found when it is split.
  if (media == "multipart/form-data" && multipart_allowed) return BodyKind::kMultipart;
  if (media != "application/json") return Unsupported(content_type, multipart_allowed, "");
  while (!params.empty()) {
    const std::size_t next = params.find(';');
    const std::string_view param = Trim(params.substr(0, next));
    params = next == std::string_view::npos ? std::string_view() : params.substr(next + 1);
    if (param.empty()) continue;
    const std::size_t eq = param.find('=');
    const std::string name = AsciiLower(Trim(param.substr(0, eq)));
    std::string value = eq == std::string_view::npos ? "" : AsciiLower(Trim(param.substr(eq + 1)));
    if (value.size() >= 2 && value.front() == '"' && value.back() == '"')
      value = value.substr(1, value.size() - 2);
    if (name != "charset")
      return Unsupported(content_type, multipart_allowed, " (unknown parameter '" + name + "')");
    if (value != "utf-8" && value != "utf8")
      return Unsupported(content_type, multipart_allowed, " (JSON bodies must be UTF-8)");
  }
  return BodyKind::kJson;
}

Result<RestBody> ReadRestBody(const httplib::Request& req, const httplib::Response& res,
                              const httplib::ContentReader& reader, BodyKind kind, std::size_t max_bytes,
                              bool keep) {
  RestBody body;
  std::size_t total = 0;
  bool too_large = false;
  // Counts every byte kept; refuses (stops reading) the first byte over the limit.
  auto take = [&](std::string& into, const char* data, std::size_t n) {
    total += n;
    if (total > max_bytes) {
      too_large = true;
      return false;
    }
    if (keep) into.append(data, n);
    return true;
  };
  bool ok = false;
  // httplib splits the body by the request's own Content-Type, whichever
  // reader is called: a multipart body goes through the multipart reader even
  // when it is only drained.
  if (req.is_multipart_form_data()) {
    ok = reader(
        [&](const httplib::MultipartFormData& part) {
          body.parts.push_back({part.name, {}});
          return true;
        },
        [&](const char* data, std::size_t n) {
          if (body.parts.empty()) return false;
          return take(body.parts.back().content, data, n);
        });
    if (kind != BodyKind::kMultipart) body.parts.clear();
  } else if (kind == BodyKind::kMultipart) {
    // httplib splits multipart bodies only when the media type is spelled in lower case.
    return InvalidArgument("multipart/form-data must be spelled in lower case in Content-Type");
  } else {
    ok = reader([&](const char* data, std::size_t n) { return take(body.json, data, n); });
  }
  const std::string limit = std::to_string(max_bytes);
  if (too_large || res.status == 413)
    return PayloadTooLarge("request body larger than the configured limit of " + limit +
                           " bytes (server.http_max_body_bytes)");
  if (!ok) {
    if (kind == BodyKind::kMultipart)
      return InvalidArgument(
          "malformed multipart/form-data body: the boundary is missing or does not match, or a part is not "
          "terminated");
    return InvalidArgument(
        "the request body could not be read (connection closed or malformed chunked framing)");
  }
  return body;
}

}  // namespace locomem::prediction
