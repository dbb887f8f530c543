#include "locomem/prediction/admission_control.h"

#include <algorithm>

namespace locomem::prediction {

std::string_view OverloadActionName(OverloadAction action) {
  switch (action) {
    case OverloadAction::kShed:
      return "shed";
    case OverloadAction::kFastPath:
      return "fast_path";
    case OverloadAction::kQueue:
      return "queue";
  }
  return "shed";
}

std::optional<OverloadAction> OverloadActionFromName(std::string_view name) {
  for (const OverloadAction a : {OverloadAction::kShed, OverloadAction::kFastPath, OverloadAction::kQueue})
    if (name == OverloadActionName(a)) return a;
  return std::nullopt;
}

std::string_view ShedReasonName(ShedReason reason) {
  switch (reason) {
    case ShedReason::kWouldStartLate:
      return "would_start_late";
    case ShedReason::kStartedLate:
      return "started_late";
    case ShedReason::kSessionCap:
      return "session_cap";
    case ShedReason::kPrincipalCap:
      return "principal_cap";
    case ShedReason::kStreamCap:
      return "stream_cap";
    case ShedReason::kQueueFull:
      return "queue_full";
    case ShedReason::kSpeechBusy:
      return "speech_busy";
  }
  return "unknown";
}

Result<AdmissionControl::Ticket> AdmissionControl::Admit(Clock::time_point deadline,
                                                         const std::string& principal, const Queue& queue,
                                                         ShedReason* reason) {
  const auto now = Clock::now();
  // A cap says the caller sent too much (429 on REST); a missed budget says
  // the server is behind (503).
  auto shed = [&](ShedReason why, std::string message) {
    if (reason != nullptr) *reason = why;
    message += "; retry later";
    return why == options_.late_reason ? Overloaded(std::move(message))
                                       : ResourceExhausted(std::move(message));
  };
  if (queue.session_queued >= options_.max_queued_per_session)
    return shed(ShedReason::kSessionCap, "the session has " + std::to_string(queue.session_queued) +
                                             " events waiting (server.max_queued_per_session)");
  Ticket t;
  t.start_by = deadline;
  if (options_.decision_budget.count() > 0) t.start_by = std::min(deadline, now + options_.decision_budget);
  if (options_.overload != OverloadAction::kQueue && options_.decision_budget.count() > 0) {
    // The later of: the queue shared by all workers, the session's own line.
    double per_event = average_run_seconds_.load();
    if (per_event == 0.0) per_event = std::chrono::duration<double>(options_.initial_run_estimate).count();
    const double ahead = std::max(static_cast<double>(queue.pending) / std::max(1, options_.workers),
                                  static_cast<double>(queue.session_queued));
    const auto wait =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(ahead * per_event));
    if (now + wait > t.start_by)
      return shed(options_.late_reason,
                  options_.stage + " would start in about " +
                      std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(wait).count()) +
                      " ms, past its decision budget of " + std::to_string(options_.decision_budget.count()) +
                      " ms (" + options_.budget_key + ")");
  }
  if (!principal.empty()) {
    std::lock_guard lock(mu_);
    std::size_t& n = outstanding_[principal];
    if (n >= options_.max_outstanding_per_principal) {
      const std::size_t held = n;
      if (n == 0) outstanding_.erase(principal);
      return shed(ShedReason::kPrincipalCap,
                  "'" + principal + "' has " + std::to_string(held) +
                      " events outstanding (server.max_outstanding_per_principal)");
    }
    ++n;
    t.principal = principal;
  }
  t.entry = ledger_.Admit(t.start_by);
  return t;
}

Status AdmissionControl::Start(Ticket& ticket, Clock::time_point now) {
  if (ticket.waiting) {
    ledger_.Started(ticket.entry);
    ticket.waiting = false;
  }
  if (options_.overload != OverloadAction::kQueue && options_.decision_budget.count() > 0 &&
      now > ticket.start_by)
    return Overloaded(options_.stage + " could not start within its decision budget of " +
                      std::to_string(options_.decision_budget.count()) +
                      " ms (" + options_.budget_key + "); retry later");
  return Status::Ok();
}

void AdmissionControl::Finish(Ticket& ticket, double run_seconds) {
  if (ticket.waiting) {
    ledger_.Started(ticket.entry);
    ticket.waiting = false;
  }
  if (run_seconds >= 0) {
    // An exponential average over about the last 20 events.
    double old = average_run_seconds_.load();
    const double next = old == 0.0 ? run_seconds : 0.95 * old + 0.05 * run_seconds;
    average_run_seconds_.compare_exchange_strong(old, next);
  }
  if (ticket.principal.empty()) return;
  std::lock_guard lock(mu_);
  const auto it = outstanding_.find(ticket.principal);
  if (it != outstanding_.end() && --it->second == 0) outstanding_.erase(it);
  ticket.principal.clear();
}

}  // namespace locomem::prediction
