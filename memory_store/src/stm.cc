#include "locomem/memory/stm.h"

#include <algorithm>
#include <cmath>

namespace locomem::memory {

const char* StmStoreKindName(StmStoreKind kind) {
  return kind == StmStoreKind::kPostgres ? "postgres" : "process";
}

Status ValidateStmConfig(const StmConfig& config) {
  if (!(config.retention_seconds > 0.0) || !std::isfinite(config.retention_seconds)) {
    return InvalidArgument("stm retention_seconds must be a positive number, got " +
                           std::to_string(config.retention_seconds));
  }
  if (config.max_entries_per_session < 1) return InvalidArgument("stm max_entries_per_session must be >= 1");
  if (config.shards < 1) return InvalidArgument("stm shards must be >= 1");
  if (config.postgres_connections < 1) return InvalidArgument("stm postgres_connections must be >= 1");
  if (config.idle_eviction.count() < 0) return InvalidArgument("stm idle_eviction must not be negative");
  return Status::Ok();
}

ShortTermMemory::ShortTermMemory(StmConfig config, SteadyClock clock)
    : config_(std::move(config)), clock_(std::move(clock)) {
  if (!clock_) clock_ = [] { return std::chrono::steady_clock::now(); };
  if (!(config_.retention_seconds > 0.0) || !std::isfinite(config_.retention_seconds)) {
    config_.retention_seconds = StmConfig{}.retention_seconds;
  }
  config_.max_entries_per_session = std::max<std::size_t>(1, config_.max_entries_per_session);
  config_.shards = std::max<std::size_t>(1, config_.shards);
  if (config_.idle_eviction.count() < 0) config_.idle_eviction = {};
  shards_.reserve(config_.shards);
  for (std::size_t i = 0; i < config_.shards; ++i) shards_.push_back(std::make_unique<Shard>());
}

ShortTermMemory::Shard& ShortTermMemory::ShardFor(const std::string& session_id) {
  return *shards_[std::hash<std::string>{}(session_id) % shards_.size()];
}

void ShortTermMemory::PruneOlderThan(Session& session, double cutoff) const {
  while (!session.entries.empty() && session.entries.front().timestamp < cutoff) session.entries.pop_front();
}

std::size_t ShortTermMemory::EvictIdleLocked(Shard& shard, std::chrono::steady_clock::time_point now) const {
  if (config_.idle_eviction.count() == 0) return 0;
  std::size_t evicted = 0;
  for (auto it = shard.sessions.begin(); it != shard.sessions.end();) {
    if (now - it->second.last_touched > config_.idle_eviction) {
      it = shard.sessions.erase(it);
      ++evicted;
    } else {
      ++it;
    }
  }
  return evicted;
}

Result<int> ShortTermMemory::Append(const std::string& session_id, const StmEntry& entry) {
  if (session_id.empty()) return InvalidArgument("session_id is empty");
  if (!std::isfinite(entry.timestamp)) return InvalidArgument("STM entry timestamp is not a finite number");
  Shard& shard = ShardFor(session_id);
  const auto now = clock_();
  std::lock_guard lock(shard.mu);
  // Sweeping the shard being written keeps eviction incremental and bounded
  // by the shard size, with no background thread required.
  EvictIdleLocked(shard, now);
  Session& session = shard.sessions[session_id];
  if (!session.entries.empty() && entry.timestamp < session.entries.back().timestamp) {
    const double newest = session.entries.back().timestamp;
    return FailedPrecondition("STM timestamp goes backwards in session '" + session_id +
                              "': " + FormatStmTimestamp(entry.timestamp) +
                              " is older than the newest entry at " + FormatStmTimestamp(newest));
  }
  session.last_touched = now;
  session.entries.push_back(entry);
  ++session.appended;
  PruneOlderThan(session, entry.timestamp - config_.retention_seconds);
  while (session.entries.size() > config_.max_entries_per_session) session.entries.pop_front();
  return static_cast<int>(session.entries.size());
}

StmContext ShortTermMemory::Context(const std::string& session_id, std::optional<double> as_of) {
  StmContext context;
  Shard& shard = ShardFor(session_id);
  const auto now = clock_();
  std::lock_guard lock(shard.mu);
  auto it = shard.sessions.find(session_id);
  if (it == shard.sessions.end()) return context;
  Session& session = it->second;
  if (config_.idle_eviction.count() > 0 && now - session.last_touched > config_.idle_eviction) {
    shard.sessions.erase(it);
    return context;
  }
  session.last_touched = now;
  context.session_events = session.appended;
  if (session.entries.empty()) return context;
  const double newest = session.entries.back().timestamp;
  context.newest_timestamp = newest;
  const double at = as_of.value_or(newest);
  const double cutoff = at - config_.retention_seconds;
  // Time only moves forward within a session (appends are never older than
  // the newest entry), so a read at or past the head can drop expired entries.
  if (at >= newest) PruneOlderThan(session, cutoff);
  for (auto e = session.entries.rbegin(); e != session.entries.rend(); ++e) {
    if (e->timestamp > at) continue;
    if (e->timestamp < cutoff) break;
    context.entries.push_back(*e);
    context.lines.push_back(FormatStmLine(*e));
  }
  return context;
}

bool ShortTermMemory::Clear(const std::string& session_id) {
  Shard& shard = ShardFor(session_id);
  std::lock_guard lock(shard.mu);
  return shard.sessions.erase(session_id) > 0;
}

std::vector<SessionSummary> ShortTermMemory::List() {
  std::vector<SessionSummary> out;
  const auto now = clock_();
  for (auto& shard : shards_) {
    std::lock_guard lock(shard->mu);
    EvictIdleLocked(*shard, now);
    for (const auto& [id, session] : shard->sessions) {
      SessionSummary s;
      s.session_id = id;
      s.entries = static_cast<int>(session.entries.size());
      s.newest_timestamp = session.entries.empty() ? 0.0 : session.entries.back().timestamp;
      out.push_back(std::move(s));
    }
  }
  std::sort(out.begin(), out.end(),
            [](const SessionSummary& a, const SessionSummary& b) { return a.session_id < b.session_id; });
  return out;
}

std::size_t ShortTermMemory::EvictIdle() {
  std::size_t evicted = 0;
  const auto now = clock_();
  for (auto& shard : shards_) {
    std::lock_guard lock(shard->mu);
    evicted += EvictIdleLocked(*shard, now);
  }
  return evicted;
}

std::size_t ShortTermMemory::SessionCount() const {
  std::size_t n = 0;
  for (const auto& shard : shards_) {
    std::lock_guard lock(shard->mu);
    n += shard->sessions.size();
  }
  return n;
}

}  // namespace locomem::memory
