#include "locomem/prediction/admission_control.h"

#include <algorithm>
#include <cmath>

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
                                                         ShedReason* reason,
                                                         std::chrono::microseconds spent) {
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
  const bool budgeted = options_.decision_budget.count() > 0;
  double per_event = average_run_seconds_.load();
  if (per_event == 0.0) per_event = std::chrono::duration<double>(options_.initial_run_estimate).count();
  const auto run = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(per_event));
  Ticket t;
  t.start_by = deadline;
  // Room for the run at twice its recent average (runs vary under load), but
  // at most half the budget: an average learned in a burst must not leave an
  // idle server no time to start anything.
  const auto reserved = options_.budget_includes_run
                            ? std::min<Clock::duration>(2 * run, options_.decision_budget / 2)
                            : Clock::duration(0);
  if (budgeted) t.start_by = std::min(deadline, now + options_.decision_budget - spent - reserved);
  if (options_.overload != OverloadAction::kQueue && budgeted) {
    // The later of: the queue shared by all workers, the session's own line.
    const double ahead = std::max(static_cast<double>(queue.pending) / std::max(1, options_.workers),
                                  static_cast<double>(queue.session_queued));
    t.estimated_wait =
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(ahead * per_event));
    const auto wait = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(ahead * per_event * WaitCorrection()));
    if (now + wait > t.start_by) {
      const auto ms = [](auto d) {
        return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(d).count());
      };
      std::string message = options_.stage + " would start in about " + ms(wait) + " ms";
      if (options_.budget_includes_run) message += " and run about " + ms(run) + " ms";
      if (spent.count() > 0)
        message += ", after arriving " + ms(spent) + " ms later than its session's recent events";
      return shed(options_.late_reason, message + ": past its decision budget of " +
                                            std::to_string(options_.decision_budget.count()) + " ms (" +
                                            options_.budget_key + ")");
    }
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
  t.admitted_at = now;
  t.entry = ledger_.Admit(t.start_by);
  return t;
}

double AdmissionControl::WaitCorrection() const {
  std::lock_guard lock(wait_mu_);
  return wait_ratio_ + 3.0 * wait_deviation_;
}

void AdmissionControl::LearnWait(const Ticket& ticket, Clock::time_point started) {
  // Only waits long enough to measure: a 0 estimate says nothing of the factor.
  if (ticket.estimated_wait < std::chrono::milliseconds(1)) return;
  const double ratio = std::chrono::duration<double>(started - ticket.admitted_at).count() /
                       std::chrono::duration<double>(ticket.estimated_wait).count();
  // Exponential averages over about the last 50 measured waits.
  std::lock_guard lock(wait_mu_);
  wait_deviation_ = 0.98 * wait_deviation_ + 0.02 * std::abs(ratio - wait_ratio_);
  wait_ratio_ = 0.98 * wait_ratio_ + 0.02 * ratio;
}

Status AdmissionControl::Start(Ticket& ticket, Clock::time_point now) {
  if (ticket.waiting) {
    ledger_.Started(ticket.entry);
    ticket.waiting = false;
    LearnWait(ticket, now);
  }
  if (options_.overload != OverloadAction::kQueue && options_.decision_budget.count() > 0 &&
      now > ticket.start_by)
    return Overloaded(options_.stage + " could not start within its decision budget of " +
                      std::to_string(options_.decision_budget.count()) + " ms (" + options_.budget_key +
                      "); retry later");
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
