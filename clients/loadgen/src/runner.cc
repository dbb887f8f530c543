#include "locomem/loadgen/runner.h"

#include <atomic>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "locomem/loadgen/rss.h"

namespace locomem::loadgen {
namespace {

using Clock = std::chrono::steady_clock;

class Run {
 public:
  Run(const RunOptions& options, Driver& driver, const std::vector<FrameItem>& items)
      : options_(options),
        driver_(driver),
        items_(items),
        schedule_(options.schedule),
        sessions_(static_cast<std::size_t>(options.schedule.sessions)) {}

  Report Execute() {
    driver_.SetLateRevisionHandler([this] { recorder_.OnLateRevision(); });
    start_ = Clock::now() + std::chrono::milliseconds(50);
    std::optional<RssSampler> rss;
    if (options_.server_pid > 0) rss.emplace(options_.server_pid, start_);
    bool warmup_marked = options_.schedule.warmup_s <= 0;
    if (warmup_marked && rss) rss->MarkWarmupDone();

    for (std::int64_t k = 0; k < schedule_.size(); ++k) {
      const Slot slot = *schedule_.At(k);
      const auto due = DueTime(slot);
      if (!warmup_marked && slot.measured) {
        std::this_thread::sleep_until(due);
        if (rss) rss->MarkWarmupDone();
        warmup_marked = true;
      }
      std::this_thread::sleep_until(due);
      Submit(slot);
    }
    if (!warmup_marked && rss) rss->MarkWarmupDone();

    // Wait for the answers (polling: callbacks run on driver threads).
    const auto last_due = schedule_.size() > 0 ? DueTime(*schedule_.At(schedule_.size() - 1)) : start_;
    const auto give_up = std::max(Clock::now(), last_due) + options_.drain;
    while (finished_.load() < schedule_.size() && Clock::now() < give_up) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    Report report;
    {
      std::lock_guard lock(mu_);
      stopped_ = true;  // answers after this moment are not counted
      report.unfinished = schedule_.size() - finished_.load();
    }
    const double elapsed = Seconds(Clock::now());
    driver_.Shutdown();
    recorder_.Fill(report, options_.schedule.warmup_s);
    report.scheduled = schedule_.size();
    report.offered_rate_eps = schedule_.total_rate();
    report.elapsed_s = elapsed;
    if (rss) report.rss = rss->Stop();
    return report;
  }

 private:
  struct SessionState {
    bool busy = false;
    std::deque<Slot> waiting;
  };

  Clock::time_point DueTime(const Slot& s) const {
    return start_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.offset_s));
  }
  double Seconds(Clock::time_point t) const { return std::chrono::duration<double>(t - start_).count(); }

  void Submit(const Slot& slot) {
    {
      std::lock_guard lock(mu_);
      SessionState& s = sessions_[static_cast<std::size_t>(slot.session)];
      if (s.busy) {
        s.waiting.push_back(slot);
        return;
      }
      s.busy = true;
    }
    Send(slot, /*from_dispatcher=*/true);
  }

  // `from_dispatcher`: sent on time by the schedule (its lateness is the
  // client's own lag), rather than after waiting for the session's previous event.
  void Send(const Slot& slot, bool from_dispatcher) {
    const auto due = DueTime(slot);
    recorder_.OnSent(from_dispatcher ? std::chrono::duration<double, std::milli>(Clock::now() - due).count()
                                     : 0.0);
    const auto called = Clock::now();
    driver_.Start(EventFor(slot, options_, items_), [this, slot, due, called](Outcome outcome) {
      const auto now = Clock::now();
      const auto latency_us = std::chrono::duration_cast<std::chrono::microseconds>(now - due).count();
      const auto call_us = std::chrono::duration_cast<std::chrono::microseconds>(now - called).count();
      {
        // Under mu_ so that an answer is either counted or unfinished, never both.
        std::lock_guard lock(mu_);
        if (stopped_) return;
        recorder_.OnDone(slot, outcome, latency_us, call_us, Seconds(now));
        finished_.fetch_add(1);
      }
      Next(slot.session);
    });
  }

  void Next(int session) {
    std::optional<Slot> next;
    {
      std::lock_guard lock(mu_);
      SessionState& s = sessions_[static_cast<std::size_t>(session)];
      if (stopped_ || s.waiting.empty()) {
        s.busy = false;
        return;
      }
      next = s.waiting.front();
      s.waiting.pop_front();
    }
    Send(*next, /*from_dispatcher=*/false);
  }

  const RunOptions& options_;
  Driver& driver_;
  const std::vector<FrameItem>& items_;
  Schedule schedule_;
  Recorder recorder_;
  Clock::time_point start_;
  std::mutex mu_;
  std::vector<SessionState> sessions_;
  bool stopped_ = false;
  std::atomic<std::int64_t> finished_{0};
};

}  // namespace

EventData EventFor(const Slot& slot, const RunOptions& options, const std::vector<FrameItem>& items) {
  EventData e;
  e.session_id = options.session_prefix + std::to_string(slot.session);
  e.event_id = e.session_id + "-" + std::to_string(slot.sequence);
  e.timestamp = options.base_timestamp + slot.offset_s;
  const auto n = static_cast<std::int64_t>(items.size());
  e.item = &items[static_cast<std::size_t>((slot.session + slot.sequence) % n)];
  return e;
}

Report RunLoad(const RunOptions& options, Driver& driver, const std::vector<FrameItem>& items) {
  Run run(options, driver, items);
  return run.Execute();
}

}  // namespace locomem::loadgen
