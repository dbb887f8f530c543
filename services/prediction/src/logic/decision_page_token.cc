#include "locomem/prediction/decision_page_token.h"

#include <algorithm>
#include <array>

#include "locomem/digest.h"
#include "locomem/prediction/rest_values.h"
#include "locomem/text.h"

namespace locomem::prediction {
namespace {

constexpr unsigned char kVersion = 1;
constexpr std::size_t kSeqBytes = 8;
constexpr std::size_t kDigestBytes = 12;
constexpr std::size_t kTokenBytes = 1 + kSeqBytes + kDigestBytes;

// One line per filter, absent ones marked apart from empty ones, so that no
// two different filter sets give the same text.
std::string Fingerprint(std::int64_t after_seq, const memory::DecisionQuery& q) {
  auto opt_text = [](const std::optional<std::string>& v) { return v ? "=" + *v : std::string("-"); };
  auto opt_num = [](const std::optional<double>& v) { return v ? "=" + text::FormatNumber(*v, 17) : "-"; };
  std::string f = "locomem.decisions.page/1\n";
  f += q.ns + "\n";
  f += opt_text(q.session_id) + "\n";
  f += opt_num(q.from) + "\n" + opt_num(q.to) + "\n";
  f += (q.mode ? "=" + std::to_string(static_cast<int>(*q.mode)) : std::string("-")) + "\n";
  f += (q.needs_confirmation ? (*q.needs_confirmation ? "=1" : "=0") : std::string("-")) + "\n";
  f += opt_text(q.principal) + "\n";
  f += std::to_string(after_seq);
  return f;
}

// The first kDigestBytes of the fingerprint's SHA-256, as raw bytes.
std::string DigestBytes(std::int64_t after_seq, const memory::DecisionQuery& q) {
  const std::string hex = Sha256Hex(Fingerprint(after_seq, q));
  std::string raw(kDigestBytes, '\0');
  for (std::size_t i = 0; i < kDigestBytes; ++i) {
    raw[i] = static_cast<char>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  }
  return raw;
}

Status Invalid(std::string why) {
  return InvalidArgument("page_token: " + why +
                         " (pass the next_page_token of the previous page, with the same filters)");
}

}  // namespace

std::string EncodeDecisionPageToken(std::int64_t after_seq, const memory::DecisionQuery& query) {
  std::string raw;
  raw.push_back(static_cast<char>(kVersion));
  for (int shift = 56; shift >= 0; shift -= 8) raw.push_back(static_cast<char>((after_seq >> shift) & 0xff));
  raw += DigestBytes(after_seq, query);
  // URL-safe and unpadded: the token goes into query strings unescaped.
  std::string token = text::Base64Encode(raw);
  std::replace(token.begin(), token.end(), '+', '-');
  std::replace(token.begin(), token.end(), '/', '_');
  token.erase(std::remove(token.begin(), token.end(), '='), token.end());
  return token;
}

Result<std::int64_t> DecodeDecisionPageToken(std::string_view token, const memory::DecisionQuery& query) {
  auto raw = DecodeBase64(token, "page_token");
  if (!raw.ok() || raw->size() != kTokenBytes || static_cast<unsigned char>((*raw)[0]) != kVersion)
    return Invalid("not a page token of this list");
  std::int64_t seq = 0;
  for (std::size_t i = 0; i < kSeqBytes; ++i) seq = (seq << 8) | static_cast<unsigned char>((*raw)[1 + i]);
  if (seq <= 0) return Invalid("not a page token of this list");
  if (raw->substr(1 + kSeqBytes) != DigestBytes(seq, query))
    return Invalid("made for other filters, or altered");
  return seq;
}

}  // namespace locomem::prediction
