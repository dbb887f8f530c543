#include "locomem/prediction/decision_access.h"

#include <chrono>
#include <cmath>
#include <utility>

#include "locomem/agent/event.h"
#include "locomem/memory/decision_log.h"
#include "locomem/prediction/decision_page_token.h"
#include "locomem/security/capability.h"
#include "locomem/security/server_security.h"

namespace locomem::prediction {
namespace {

Status NoRecord(const std::string& ns, const std::string& event_id) {
  return NotFound("no decision record of event '" + event_id + "' in namespace '" + ns + "'");
}

}  // namespace

DecisionAccess::DecisionAccess(memory::DecisionLogOpener open, std::string default_ns, std::size_t max_idle,
                               std::string unavailable)
    : open_(std::move(open)),
      default_ns_(std::move(default_ns)),
      max_idle_(max_idle),
      unavailable_(std::move(unavailable)) {}

std::shared_ptr<DecisionAccess> DecisionAccess::Open(memory::DecisionLogOpener open, std::string default_ns,
                                                     std::size_t max_idle_readers) {
  return std::shared_ptr<DecisionAccess>(
      new DecisionAccess(std::move(open), std::move(default_ns), max_idle_readers, ""));
}

std::shared_ptr<DecisionAccess> DecisionAccess::Unavailable(std::string why) {
  return std::shared_ptr<DecisionAccess>(new DecisionAccess(nullptr, "", 0, std::move(why)));
}

Status DecisionAccess::CheckAvailable() const {
  if (unavailable_.empty()) return Status::Ok();
  return Status(StatusCode::kUnimplemented,
                "this locomem-prediction keeps no decision records: " + unavailable_);
}

Result<std::optional<std::string>> DecisionAccess::ReaderScope(const security::Principal* caller,
                                                               const std::string& ns) const {
  LOCOMEM_RETURN_IF_ERROR(CheckAvailable());
  if (caller == nullptr) return std::optional<std::string>();
  LOCOMEM_RETURN_IF_ERROR(security::ServerSecurity::CheckNamespace(*caller, ns));
  if (security::Allows(caller->role, security::Capability::kReadAllDecisions))
    return std::optional<std::string>();
  if (security::Allows(caller->role, security::Capability::kReadOwnDecisions))
    return std::optional<std::string>(caller->name);
  return PermissionDenied("'" + caller->name + "' has role " + std::string(security::RoleName(caller->role)) +
                          ", which reads no decision records");
}

Result<memory::DecisionRecord> DecisionAccess::Get(const security::Principal* caller,
                                                   const std::string& ns_in, const std::string& event_id) {
  const std::string ns = ns_in.empty() ? default_ns_ : ns_in;
  // The identifier rules of the stored data (agent/event.h): a malformed one names no record.
  if (!ns_in.empty()) LOCOMEM_RETURN_IF_ERROR(agent::ValidateNamespace(ns_in));
  if (event_id.empty()) return InvalidArgument("event_id: empty (name the event whose record to read)");
  LOCOMEM_RETURN_IF_ERROR(agent::ValidateEventId(event_id));
  LOCOMEM_ASSIGN_OR_RETURN(const std::optional<std::string> only, ReaderScope(caller, ns));
  LOCOMEM_ASSIGN_OR_RETURN(auto log, Acquire());
  auto record = log->Get(ns, event_id);
  Release(std::move(log));
  if (!record.ok()) return record.status().code() == StatusCode::kNotFound ? NoRecord(ns, event_id) : record;
  // Another principal's record is answered as absent: its existence is not the caller's to learn.
  if (only && record->principal != *only) return NoRecord(ns, event_id);
  return record;
}

Result<DecisionListPage> DecisionAccess::List(const security::Principal* caller,
                                              const DecisionListRequest& r) {
  memory::DecisionQuery q;
  q.ns = r.ns.empty() ? default_ns_ : r.ns;
  if (!r.ns.empty()) LOCOMEM_RETURN_IF_ERROR(agent::ValidateNamespace(r.ns));
  if (r.session_id) LOCOMEM_RETURN_IF_ERROR(agent::ValidateSessionId(*r.session_id));
  LOCOMEM_ASSIGN_OR_RETURN(q.principal, ReaderScope(caller, q.ns));
  if (r.page_size < 0 || r.page_size > kMaxPageSize)
    return InvalidArgument("page_size: " + std::to_string(r.page_size) + " is not between 1 and " +
                           std::to_string(kMaxPageSize) +
                           " (0 or absent: " + std::to_string(kDefaultPageSize) + ")");
  for (const auto& [name, t] : {std::pair{"from", r.from}, std::pair{"to", r.to}}) {
    if (t && !std::isfinite(*t))
      return InvalidArgument(std::string(name) + ": not a finite number of seconds");
  }
  if (r.from && r.to && !(*r.from < *r.to))
    return InvalidArgument("from: must be before to (from is inclusive, to exclusive)");
  q.session_id = r.session_id;
  q.from = r.from;
  q.to = r.to;
  q.mode = r.mode;
  q.needs_confirmation = r.needs_confirmation;
  q.limit = r.page_size == 0 ? kDefaultPageSize : r.page_size;
  if (!r.page_token.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(q.after_seq, DecodeDecisionPageToken(r.page_token, q));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto log, Acquire());
  auto page = log->List(q);
  Release(std::move(log));
  if (!page.ok()) return page.status();
  DecisionListPage out;
  out.records = std::move(page->records);
  if (page->next_seq > 0) out.next_page_token = EncodeDecisionPageToken(page->next_seq, q);
  return out;
}

Result<memory::DecisionFeedback> DecisionAccess::LinkFeedback(const std::string& ns,
                                                              const std::string& event_id, Mode confirmed,
                                                              const std::string& principal) {
  LOCOMEM_RETURN_IF_ERROR(CheckAvailable());
  memory::DecisionFeedback f;
  f.ns = ns.empty() ? default_ns_ : ns;
  f.event_id = event_id;
  f.confirmed_mode = confirmed;
  f.principal = principal;
  f.at = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  LOCOMEM_ASSIGN_OR_RETURN(auto log, Acquire());
  const Status linked = log->AddFeedback(f);
  Release(std::move(log));
  if (!linked.ok()) return linked;
  return f;
}

Status DecisionAccess::RecordConfig(const std::string& sha256, const std::string& text) {
  LOCOMEM_RETURN_IF_ERROR(CheckAvailable());
  LOCOMEM_ASSIGN_OR_RETURN(auto log, Acquire());
  const Status put = log->PutConfig(sha256, text);
  Release(std::move(log));
  return put;
}

Result<std::vector<memory::DecisionFeedback>> DecisionAccess::FeedbackOf(const std::string& ns,
                                                                         const std::string& event_id) {
  LOCOMEM_RETURN_IF_ERROR(CheckAvailable());
  LOCOMEM_ASSIGN_OR_RETURN(auto log, Acquire());
  auto feedback = log->FeedbackOf(ns.empty() ? default_ns_ : ns, event_id);
  Release(std::move(log));
  return feedback;
}

Result<std::unique_ptr<memory::DecisionLog>> DecisionAccess::Acquire() {
  {
    std::lock_guard lock(mu_);
    if (!idle_.empty()) {
      auto log = std::move(idle_.back());
      idle_.pop_back();
      return log;
    }
  }
  auto opened = open_();
  if (!opened.ok()) return opened.status().WithContext("decision records");
  return std::move(opened).value();
}

void DecisionAccess::Release(std::unique_ptr<memory::DecisionLog> log) {
  std::lock_guard lock(mu_);
  if (idle_.size() < max_idle_) idle_.push_back(std::move(log));
}

}  // namespace locomem::prediction
