#include "locomem/prediction/rest_decisions.h"

#include <charconv>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_log.h"
#include "locomem/mode_text.h"
#include "locomem/prediction/rest_values.h"

namespace locomem::prediction {
namespace {

/// Refuses parameters outside `known` and any given twice.
Status CheckNames(const QueryParams& params, std::initializer_list<std::string_view> known) {
  for (const auto& [name, value] : params) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || name == k;
    if (!ok) {
      std::string list;
      for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      return InvalidArgument(name + ": unknown query parameter (expected " + list + ")");
    }
    if (params.count(name) > 1) return InvalidArgument(name + ": given more than once");
  }
  return Status::Ok();
}

/// The non-empty value of `name`, if given.
std::optional<std::string> Value(const QueryParams& params, const std::string& name) {
  const auto it = params.find(name);
  if (it == params.end() || it->second.empty()) return std::nullopt;
  return it->second;
}

}  // namespace

Result<DecisionListRequest> ParseDecisionListQuery(const QueryParams& params) {
  LOCOMEM_RETURN_IF_ERROR(CheckNames(params, {"namespace", "session_id", "from", "to", "mode",
                                              "needs_confirmation", "page_token", "page_size"}));
  DecisionListRequest r;
  r.ns = Value(params, "namespace").value_or("");
  r.session_id = Value(params, "session_id");
  for (const char* name : {"from", "to"}) {
    if (auto v = Value(params, name)) {
      LOCOMEM_ASSIGN_OR_RETURN(const double t, ParseTimestampText(*v, name));
      (std::string_view(name) == "from" ? r.from : r.to) = t;
    }
  }
  if (auto v = Value(params, "mode")) {
    r.mode = ModeFromText(*v);
    if (!r.mode)
      return InvalidArgument("mode: '" + v->substr(0, 64) +
                             "' is not a locomotion mode (its name, abbreviation or number 1-12)");
  }
  if (auto v = Value(params, "needs_confirmation")) {
    if (*v != "true" && *v != "false")
      return InvalidArgument("needs_confirmation: '" + v->substr(0, 64) + "' is neither true nor false");
    r.needs_confirmation = *v == "true";
  }
  r.page_token = Value(params, "page_token").value_or("");
  if (auto v = Value(params, "page_size")) {
    const auto [end, ec] = std::from_chars(v->data(), v->data() + v->size(), r.page_size);
    if (ec != std::errc() || end != v->data() + v->size())
      return InvalidArgument("page_size: '" + v->substr(0, 64) + "' is not a whole number");
  }
  return r;
}

Result<std::string> ParseDecisionGetQuery(const QueryParams& params) {
  LOCOMEM_RETURN_IF_ERROR(CheckNames(params, {"namespace"}));
  return Value(params, "namespace").value_or("");
}

std::string DecisionRecordJson(const memory::DecisionRecord& record,
                               const std::vector<memory::DecisionFeedback>* feedback) {
  std::string line = memory::DecisionJsonLine(record);
  if (feedback == nullptr) return line;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : *feedback) {
    list.push_back({{"confirmed_mode", std::string(ModeName(f.confirmed_mode))},
                    {"principal", f.principal},
                    {"at", f.at},
                    {"decision_seq", f.decision_seq},
                    {"decision_sha256", f.decision_sha256}});
  }
  // Beside the body's keys, like the chain's two hashes: not part of what is hashed.
  nlohmann::json j = nlohmann::json::parse(line);
  j["feedback"] = std::move(list);
  return j.dump();
}

std::string DecisionPageJson(const DecisionListPage& page) {
  std::string out = "{\"decisions\":[";
  for (std::size_t i = 0; i < page.records.size(); ++i) {
    if (i > 0) out += ',';
    out += DecisionRecordJson(page.records[i]);
  }
  out += "],\"next_page_token\":" + nlohmann::json(page.next_page_token).dump() + "}";
  return out;
}

}  // namespace locomem::prediction
