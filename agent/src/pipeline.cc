// The per-event pipeline of docs/METHOD.md (see pipeline.h for the contract).
#include "locomem/agent/pipeline.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <functional>
#include <mutex>
#include <random>
#include <unordered_map>

#include "locomem/agent/place_descriptor.h"
#include "locomem/agent/speech/hearing.h"
#include "text_util.h"

namespace locomem::agent {
namespace {

using Clock = std::chrono::steady_clock;

/// Memory failures that mean "memory is down": the pipeline degrades to NoMem.
bool IsUnreachable(const Status& s) {
  return s.code() == StatusCode::kUnavailable || s.code() == StatusCode::kDeadlineExceeded;
}

struct SessionState {
  std::int64_t cycles = 0;
  /// The last final mode with its confidence and capture time: the guard's
  /// previous mode when STM is not used (NoMem, degraded).
  std::optional<PreviousMode> last;
  Clock::time_point last_touched{};
};

/// Per-session counters, sharded so that sessions never contend on one lock.
/// An entry idle for longer than `idle` (PipelineConfig::session_idle_eviction,
/// the STM's idle eviction) is gone: a returning session id starts afresh,
/// as its STM does. Each access sweeps its own shard; EvictIdle() sweeps all.
class SessionTable {
 public:
  explicit SessionTable(Clock::duration idle) : idle_(idle) {}
  SessionState Get(const std::string& id) {
    Shard& s = ShardFor(id);
    const auto now = Clock::now();
    std::lock_guard lock(s.mu);
    SweepLocked(s, now);
    const auto it = s.map.find(id);
    return it == s.map.end() ? SessionState{} : it->second;
  }
  void Complete(const std::string& id, const PreviousMode& final_mode) {
    Shard& s = ShardFor(id);
    const auto now = Clock::now();
    std::lock_guard lock(s.mu);
    SweepLocked(s, now);
    SessionState& st = s.map[id];
    ++st.cycles;
    st.last = final_mode;
    st.last_touched = now;
  }
  void Erase(const std::string& id) {
    Shard& s = ShardFor(id);
    std::lock_guard lock(s.mu);
    s.map.erase(id);
  }
  std::size_t EvictIdle() {
    const auto now = Clock::now();
    std::size_t evicted = 0;
    for (Shard& s : shards_) {
      std::lock_guard lock(s.mu);
      const std::size_t before = s.map.size();
      SweepLocked(s, now);
      evicted += before - s.map.size();
    }
    return evicted;
  }
  std::size_t Size() {
    std::size_t n = 0;
    for (Shard& s : shards_) {
      std::lock_guard lock(s.mu);
      n += s.map.size();
    }
    return n;
  }

 private:
  static constexpr std::size_t kShards = 32;
  struct Shard {
    std::mutex mu;
    std::unordered_map<std::string, SessionState> map;
  };
  void SweepLocked(Shard& s, Clock::time_point now) const {
    if (idle_ <= Clock::duration::zero()) return;
    std::erase_if(s.map, [&](const auto& kv) { return now - kv.second.last_touched > idle_; });
  }
  Shard& ShardFor(const std::string& id) { return shards_[std::hash<std::string>{}(id) % kShards]; }
  Clock::duration idle_;
  std::array<Shard, kShards> shards_;
};

class Stopwatch {
 public:
  explicit Stopwatch(std::vector<StageTiming>& out) : out_(out) {}
  void Record(const char* stage) {
    const auto now = Clock::now();
    out_.push_back({stage, std::chrono::duration<double, std::milli>(now - last_).count()});
    last_ = now;
  }
  void Restart() { last_ = Clock::now(); }

 private:
  std::vector<StageTiming>& out_;
  Clock::time_point last_ = Clock::now();
};

bool IsUnreachableStatus(const Status& s) {
  return IsUnreachable(s);
}

/// A backend that delegated (FallbackBackend) names the one that answered:
/// it becomes the result's backend (the one that produced `final`), and its reason is added to the result's.
void NoteAnswerer(const PerceptionOutput& out, std::string_view called, PredictionResult& r) {
  r.backend = out.answered_by.empty() ? std::string(called) : out.answered_by;
  if (out.fallback_reason.empty()) return;
  if (r.fallback_reason.empty()) {
    r.fallback_reason = out.fallback_reason;
  } else if (r.fallback_reason.find(out.fallback_reason) == std::string::npos) {
    r.fallback_reason += "; " + out.fallback_reason;
  }
}

Status CheckEventId(const std::string& id) {
  if (id.size() > 128)
    return InvalidArgument("event_id is " + std::to_string(id.size()) + " bytes, more than 128");
  if (text::FirstInvalidUtf8(id) != std::string::npos) return InvalidArgument("event_id is not valid UTF-8");
  for (char ch : id) {
    if (static_cast<unsigned char>(ch) < 0x20)
      return InvalidArgument("event_id contains a control character");
  }
  return Status::Ok();
}

/// Whether trusted remembered scenes that look like this one mostly name a
/// mode other than `perceived` (PipelineConfig::conflict_min_events).
bool MemoryConflict(const std::vector<LtmHit>& places, Mode perceived, const PipelineConfig& cfg) {
  if (cfg.conflict_min_events <= 0) return false;
  std::array<int, kModeCount> votes{};
  int trusted = 0;
  for (const LtmHit& h : places) {
    const bool trusted_mode = h.event.confirmed_mode || h.event.label_source == LabelSource::kSelfLabelled;
    if (!trusted_mode || h.image_similarity < cfg.conflict_similarity) continue;
    ++votes[static_cast<std::size_t>(ModeIndex(h.event.effective_mode()))];
    ++trusted;
  }
  if (trusted < cfg.conflict_min_events) return false;
  const auto top = std::max_element(votes.begin(), votes.end());
  return 2 * *top > trusted && ModeAt(static_cast<int>(top - votes.begin())) != perceived;
}

/// How far memory may trust the final answer (see PipelineConfig): a guard
/// override is never remembered as what the worker did, and only a clear
/// command that frames and memory agreed with, answered confidently and not
/// refined, labels its own frames.
LabelSource LabelSourceOf(const PredictionResult& r, const Perception& final_p, const PipelineConfig& cfg) {
  if (r.guard.overridden) return LabelSource::kGuardOverride;
  const Scores& s = r.initial.scores;
  const bool clear_and_consistent = r.refine_reason.empty() && s.vagueness <= cfg.self_label_max_vagueness &&
                                    s.discrepancy <= cfg.self_label_max_discrepancy &&
                                    final_p.scores.confidence >= cfg.self_label_min_confidence;
  return clear_and_consistent ? LabelSource::kSelfLabelled : LabelSource::kPrediction;
}

/// Place recall (PipelineConfig::place_top_k): the store ranks by composite
/// score, so ask for three times as many and keep the best by set
/// similarity. Memory down degrades the event (as every memory step does);
/// any other failure of this extra read only loses the place evidence.
void RecallPlaces(memory::MemoryBackend& mem, const std::string& ns, const std::vector<float>& text_emb,
                  const std::vector<float>& image_emb, const std::vector<float>& frame_set, double timestamp,
                  int top_k, const memory::CallOptions& mopts, std::vector<LtmHit>& out,
                  PredictionResult& r) {
  LtmQuery q;
  q.ns = ns;
  q.text_embedding = text_emb;
  q.image_embedding = image_emb;
  q.frame_set = frame_set;
  q.discrepancy = 1.0;  // rank by the frames alone
  q.top_k = std::min(100, 3 * top_k);
  q.as_of = timestamp;
  q.reinforce = false;
  auto hits = mem.QueryLtm(q, mopts);
  if (!hits.ok()) {
    if (IsUnreachable(hits.status())) {
      r.degraded = true;
      if (r.fallback_reason.empty())
        r.fallback_reason = "memory unreachable (place recall): " + hits.status().ToString();
    } else if (r.fallback_reason.empty()) {
      r.fallback_reason = "place recall failed, no place memory used: " + hits.status().ToString();
    }
    return;
  }
  out = std::move(hits).value();
  std::stable_sort(out.begin(), out.end(),
                   [](const LtmHit& a, const LtmHit& b) { return a.image_similarity > b.image_similarity; });
  if (out.size() > static_cast<std::size_t>(top_k)) out.resize(static_cast<std::size_t>(top_k));
}

/// What the session record remembers of a final result.
PreviousMode AsPrevious(const PredictionResult& r) {
  return {r.final.mode, r.final.scores.confidence, r.timestamp};
}

/// The guard's previous mode for an event at `now`: the newest STM entry, or
/// (NoMem, degraded) the session record; none when it is older than the window.
std::optional<PreviousMode> GuardPrevious(bool from_stm, const StmContext& stm,
                                          const std::optional<PreviousMode>& record, double now,
                                          double window_seconds) {
  std::optional<PreviousMode> previous;
  if (from_stm) {
    const StmEntry* newest = nullptr;
    for (const StmEntry& e : stm.entries) {
      if (!newest || e.timestamp > newest->timestamp) newest = &e;
    }
    if (newest) previous = PreviousMode{newest->mode, newest->scores.confidence, newest->timestamp};
  } else {
    previous = record;
  }
  // Same boundary as STM retention: an entry exactly `window` old still counts.
  if (previous && now - previous->timestamp > window_seconds) previous.reset();
  return previous;
}

/// Hides what the caller may not read of the retrieved events (see RequestOptions::may_read_memory).
void RedactUnreadable(std::vector<LtmHit>& hits, const RequestOptions& opts) {
  if (!opts.may_read_memory) return;
  for (LtmHit& h : hits) {
    if (opts.may_read_memory(h.event)) continue;
    h.event.id.clear();
    h.event.session_id.clear();
    h.event.command = kRedactedMemory;
    h.event.summary = kRedactedMemory;
  }
}

}  // namespace

std::string_view ConditionName(Condition c) {
  switch (c) {
    case Condition::kNoMem:
      return "nomem";
    case Condition::kStmOnly:
      return "stm";
    case Condition::kStmLtm:
      return "stm+ltm";
  }
  return "stm+ltm";
}

std::optional<Condition> ConditionFromName(std::string_view name) {
  const std::string n = text::AsciiLower(text::Trim(name));
  if (n == "nomem" || n == "no_mem" || n == "none") return Condition::kNoMem;
  if (n == "stm" || n == "stmonly" || n == "stm_only") return Condition::kStmOnly;
  if (n == "stm+ltm" || n == "stm_ltm" || n == "stmltm" || n == "full") return Condition::kStmLtm;
  return std::nullopt;
}

double Clarity(const Scores& s, const PipelineConfig& cfg) {
  return cfg.clarity_w_vagueness * (1.0 - s.vagueness) + cfg.clarity_w_discrepancy * (1.0 - s.discrepancy) +
         cfg.clarity_w_confidence * s.confidence;
}

double ClarityThreshold(std::int64_t cycles_so_far, const PipelineConfig& cfg) {
  const double cycles = static_cast<double>(std::max<std::int64_t>(0, cycles_so_far));
  return std::min(cfg.threshold_max, cfg.threshold_base + cfg.threshold_step * cycles);
}

struct Pipeline::Impl {
  PipelineConfig cfg;
  std::shared_ptr<PerceptionBackend> backend;
  std::shared_ptr<TextEmbedder> text_embedder;
  std::shared_ptr<ImageEmbedder> image_embedder;
  std::shared_ptr<memory::MemoryBackend> memory;
  SafetyGuard guard;
  std::unique_ptr<SessionTable> sessions;
  std::atomic<std::uint64_t> id_counter{0};
  std::uint64_t id_prefix = 0;

  std::string NewEventId() {
    char buf[48];
    std::snprintf(buf, sizeof(buf), "evt-%016llx-%08llx", static_cast<unsigned long long>(id_prefix),
                  static_cast<unsigned long long>(id_counter.fetch_add(1) + 1));
    return buf;
  }
};

Pipeline::Pipeline(PipelineConfig cfg, std::shared_ptr<PerceptionBackend> backend,
                   std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
                   std::shared_ptr<memory::MemoryBackend> memory)
    : Pipeline(std::move(cfg), std::move(backend), std::move(text_embedder), std::move(image_embedder),
               std::move(memory), SafetyGuard()) {}

Pipeline::Pipeline(PipelineConfig cfg, std::shared_ptr<PerceptionBackend> backend,
                   std::shared_ptr<TextEmbedder> text_embedder, std::shared_ptr<ImageEmbedder> image_embedder,
                   std::shared_ptr<memory::MemoryBackend> memory, SafetyGuard guard)
    : impl_(std::make_unique<Impl>()) {
  impl_->cfg = std::move(cfg);
  impl_->sessions = std::make_unique<SessionTable>(impl_->cfg.session_idle_eviction);
  impl_->backend = std::move(backend);
  impl_->text_embedder = std::move(text_embedder);
  impl_->image_embedder = std::move(image_embedder);
  impl_->memory = std::move(memory);
  impl_->guard = std::move(guard);
  std::random_device rd;
  impl_->id_prefix = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  WarmUpPlaceDescriptor();
}

Pipeline::~Pipeline() = default;

const PipelineConfig& Pipeline::config() const {
  return impl_->cfg;
}
const SafetyGuard& Pipeline::guard() const {
  return impl_->guard;
}

void Pipeline::EndSession(const std::string& session_id) {
  impl_->sessions->Erase(session_id);
}

std::size_t Pipeline::EvictIdleSessions() {
  return impl_->sessions->EvictIdle();
}

std::size_t Pipeline::SessionCount() const {
  return impl_->sessions->Size();
}

namespace {

/// Step 7: the final event into LTM (STM+LTM) and STM (STMOnly, STM+LTM)
/// with the initial perception's scores and the embeddings. LTM first: it is
/// the store that can refuse the event (a duplicate id, a foreign embedding
/// size), and a refused event must leave STM untouched too. An unreachable
/// memory marks the result degraded (and skips the rest) instead of failing.
Status StoreFinal(memory::MemoryBackend& mem, const DeferredStore& d, const memory::CallOptions& mopts,
                  PredictionResult& r, double timestamp) {
  auto degrade = [&](const Status& s, const char* what) {
    r.degraded = true;
    if (r.fallback_reason.empty())
      r.fallback_reason = std::string("memory unreachable (") + what + "): " + s.ToString();
  };
  if (d.store_ltm) {
    LtmEvent le;
    le.id = r.event_id;
    le.ns = d.ns;
    le.text_embedding = d.text_embedding;
    le.image_embedding = d.image_embedding;
    le.mode = r.final.mode;
    le.scores = r.initial.scores;
    le.command = d.command;
    le.summary = r.final.short_summary;
    le.timestamp = timestamp;
    le.importance = r.initial.scores.importance;
    le.last_reinforced = timestamp;
    le.category = IsSafetyCritical(le.mode) ? LtmCategory::kSafetyCritical : LtmCategory::kRoutine;
    le.session_id = r.session_id;
    le.frame_set = d.frame_set;
    le.label_source = r.label_source;
    auto added = mem.AddLtmEvent(le, mopts);
    if (!added.ok()) {
      if (!IsUnreachableStatus(added.status())) return added.status().WithContext("long-term memory store");
      degrade(added.status(), "ltm store");
      return Status::Ok();
    }
  }
  if (d.store_stm) {
    StmEntry e;
    e.event_id = r.event_id;
    e.timestamp = timestamp;
    e.mode = r.final.mode;
    e.command = d.command;
    e.environment = r.final.environment;
    e.primary_object = r.final.primary_object;
    e.short_summary = r.final.short_summary;
    e.scores = r.final.scores;
    if (Status s = mem.AppendStm(r.session_id, e, mopts); !s.ok()) {
      if (!IsUnreachableStatus(s)) return s.WithContext("short-term memory append");
      degrade(s, "stm append");
    }
  }
  return Status::Ok();
}

}  // namespace

Status Pipeline::Commit(PredictionResult& result, const RequestOptions& opts) {
  Impl& im = *impl_;
  if (!result.deferred) return FailedPrecondition("event " + result.event_id + " has nothing left to commit");
  const DeferredStore& d = *result.deferred;
  if ((d.store_stm || d.store_ltm) && !im.memory) return FailedPrecondition("pipeline has no memory backend");
  if (d.store_stm || d.store_ltm) {
    const memory::CallOptions mopts{opts.deadline};
    LOCOMEM_RETURN_IF_ERROR(StoreFinal(*im.memory, d, mopts, result, result.timestamp));
  }
  im.sessions->Complete(result.session_id, AsPrevious(result));
  result.deferred.reset();
  return Status::Ok();
}

Result<PredictionResult> Pipeline::Predict(Event event, const RequestOptions& opts) {
  Impl& im = *impl_;
  const auto start = Clock::now();
  LOCOMEM_RETURN_IF_ERROR(ValidateEventFields(event.session_id, event.timestamp, event.command));
  for (int i = 0; i < kFrameCount; ++i) {
    if (event.frames.frames[static_cast<std::size_t>(i)].empty()) {
      return InvalidArgument("frame " + std::to_string(i + 1) + " of 9 is missing (decode the frames first)");
    }
  }
  const std::shared_ptr<PerceptionBackend>& backend = opts.backend ? opts.backend : im.backend;
  if (!backend) return FailedPrecondition("pipeline has no perception backend");
  const DeferredStore* replay = opts.replay;
  LOCOMEM_RETURN_IF_ERROR(CheckEventId(event.event_id));
  if (event.event_id.empty()) event.event_id = im.NewEventId();

  const Condition condition = opts.condition.value_or(im.cfg.condition);
  const bool guard_on = opts.guard_enabled.value_or(im.cfg.guard_enabled);
  const std::string ns = (opts.ns && !opts.ns->empty()) ? *opts.ns : im.cfg.ns;
  if (opts.deadline && Clock::now() >= *opts.deadline) {
    return DeadlineExceeded("the request deadline expired before the pipeline started");
  }
  bool use_stm = condition != Condition::kNoMem;
  bool use_ltm = condition == Condition::kStmLtm;
  if ((use_stm || use_ltm) && !im.memory) {
    return FailedPrecondition("pipeline has no memory backend; only the nomem condition is available");
  }
  if (use_ltm && (!im.text_embedder || !im.image_embedder)) {
    return FailedPrecondition(
        "pipeline has no embedders; the stm+ltm condition needs text and image embedders");
  }

  PredictionResult r;
  r.event_id = event.event_id;
  r.session_id = event.session_id;
  r.heard = event.heard;
  r.timestamp = event.timestamp;
  r.condition = condition;
  r.backend = std::string(backend->name());
  const memory::CallOptions mopts{opts.deadline};
  SessionState state = im.sessions->Get(event.session_id);
  if (replay) {
    // Same inputs as the first run of this event (nothing was stored since).
    state.cycles = replay->cycles_so_far;
    state.last = replay->previous_mode;
    use_stm = use_stm && replay->store_stm;
    use_ltm = use_ltm && replay->store_ltm;
    r.degraded = replay->degraded;
  }
  Stopwatch sw(r.timings);
  auto degrade = [&](const Status& s, const char* what) {
    r.degraded = true;
    use_stm = use_ltm = false;
    if (r.fallback_reason.empty())
      r.fallback_reason = std::string("memory unreachable (") + what + "): " + s.ToString();
  };

  // STM as of this event's capture time (before this event is appended).
  PerceptionContext pctx;
  pctx.deadline = opts.deadline;
  pctx.ns = ns;
  if (use_stm && replay) {
    pctx.stm = replay->stm;
  } else if (use_stm) {
    auto stm = im.memory->GetStmContext(event.session_id, event.timestamp, mopts);
    if (stm.ok()) {
      pctx.stm = std::move(stm).value();
      // The STM append at the end would refuse an event older than the
      // session's newest entry, but only after perception and an LTM query
      // (which reinforces its hits). Refusing it here, before any work,
      // keeps a rejected event free of side effects.
      if (pctx.stm.newest_timestamp && event.timestamp < *pctx.stm.newest_timestamp) {
        return FailedPrecondition("timestamp goes backwards in session '" + event.session_id + "': " +
                                  std::to_string(event.timestamp) + " is older than its newest event at " +
                                  std::to_string(*pctx.stm.newest_timestamp));
      }
    } else if (IsUnreachable(stm.status())) {
      degrade(stm.status(), "stm read");
    } else {
      return stm.status().WithContext("short-term memory");
    }
    sw.Record("stm_read");
  }

  // Embeddings of the command and the frames (only LTM uses them).
  std::vector<float> text_emb, image_emb, frame_set;
  if (use_ltm && replay) {
    text_emb = replay->text_embedding;
    image_emb = replay->image_embedding;
    frame_set = replay->frame_set;
  } else if (use_ltm) {
    // The frame set is described once: the image embedder may pool it.
    frame_set = DescribeFrameSet(event.frames);
    auto te = im.text_embedder->Embed(event.command);
    auto ie = te.ok() ? im.image_embedder->EmbedDescribed(event.frames, frame_set)
                      : Result<std::vector<float>>(te.status());
    if (!te.ok() || !ie.ok()) {
      const Status s = te.ok() ? ie.status() : te.status();
      if (!IsUnreachable(s)) return s.WithContext("embedding");
      r.degraded = true;
      use_ltm = false;
      r.fallback_reason = "embedder unreachable, long-term memory skipped: " + s.ToString();
      frame_set.clear();
    } else {
      text_emb = std::move(te).value();
      image_emb = std::move(ie).value();
    }
    sw.Record("embed");
  }

  // Place recall: what happened where the frames looked like these. A read
  // that reinforces nothing (it runs on every event); the refinement query
  // below is the retrieval that counts.
  if (replay) {
    pctx.place_memories = replay->place_memories;
  } else if (use_ltm && im.cfg.place_top_k > 0 && !frame_set.empty()) {
    RecallPlaces(*im.memory, ns, text_emb, image_emb, frame_set, event.timestamp, im.cfg.place_top_k, mopts,
                 pctx.place_memories, r);
    RedactUnreadable(pctx.place_memories, opts);
    if (r.degraded) use_stm = use_ltm = false;
    sw.Record("place_recall");
  }

  sw.Restart();
  auto perceived = backend->Perceive(event, pctx);
  if (!perceived.ok()) return perceived.status().WithContext("perception (" + r.backend + ")");
  LOCOMEM_RETURN_IF_ERROR(
      ValidatePerception(perceived->perception).WithContext("perception (" + r.backend + ")"));
  sw.Record("perceive");
  NoteAnswerer(*perceived, backend->name(), r);
  r.initial = perceived->perception;
  // A poorly heard command is a vague one (before clarity is judged).
  speech::ApplyHearing(r.initial, event.heard);
  r.llm_tokens += perceived->usage.total();
  r.clarity = Clarity(r.initial.scores, im.cfg);
  r.threshold = ClarityThreshold(state.cycles, im.cfg);
  Perception final_p = r.initial;

  const bool conflict = MemoryConflict(pctx.place_memories, r.initial.mode, im.cfg);
  const bool refine = use_ltm && (r.clarity <= r.threshold || conflict);
  if (refine && !replay) {
    // The store refuses an id it holds only at step 7, after this query
    // reinforced its hits: refuse such an event here, before it changes anything.
    if (auto held = im.memory->GetLtmEvent(event.event_id, mopts); held.ok()) {
      return Status(StatusCode::kAlreadyExists,
                    "long-term memory store: id '" + event.event_id + "' already exists");
    }
  }
  if (refine) {
    r.refine_reason = r.clarity <= r.threshold ? "clarity" : "memory conflict";
    LtmQuery q;
    q.ns = ns;
    q.text_embedding = text_emb;
    q.image_embedding = image_emb;
    q.frame_set = frame_set;
    q.discrepancy = r.initial.scores.discrepancy;
    q.top_k = im.cfg.ltm_top_k;
    q.as_of = event.timestamp;
    q.reinforce = opts.reinforce_ltm.value_or(true);
    auto hits = im.memory->QueryLtm(q, mopts);
    sw.Record("ltm_query");
    if (hits.ok()) {
      r.retrieved = std::move(hits).value();
      RedactUnreadable(r.retrieved, opts);
      auto refined = backend->Refine(event, pctx, r.retrieved, r.initial);
      if (refined.ok()) {
        if (Status v = ValidatePerception(refined->perception); !v.ok()) {
          r.fallback_reason =
              "refinement returned an invalid record, initial perception kept: " + v.ToString();
        } else {
          final_p = refined->perception;
          speech::ApplyHearing(final_p, event.heard);
          r.refined = true;
          NoteAnswerer(*refined, backend->name(), r);
        }
        r.llm_tokens += refined->usage.total();
      } else {
        r.fallback_reason = "refinement failed, initial perception kept: " + refined.status().ToString();
      }
      sw.Record("refine");
    } else if (IsUnreachable(hits.status())) {
      degrade(hits.status(), "ltm query");
    } else {
      return hits.status().WithContext("long-term memory");
    }
  }

  // Safety guard against the worker's last mode inside the window: the newest
  // STM entry, or the pipeline's own record when STM is not used (NoMem, degraded).
  const std::optional<PreviousMode> previous =
      replay ? replay->previous_mode
             : GuardPrevious(condition != Condition::kNoMem && !r.degraded, pctx.stm, state.last,
                             event.timestamp, im.cfg.guard_window_seconds);
  if (guard_on) {
    r.guard = im.guard.Check(previous, final_p);
    if (r.guard.overridden) {
      const std::size_t idx = static_cast<std::size_t>(ModeIndex(r.guard.final_mode));
      final_p.mode = r.guard.final_mode;
      // The replacement's own probability, not the model's confidence in what it said.
      if (final_p.mode_probabilities.size() == static_cast<std::size_t>(kModeCount)) {
        final_p.scores.confidence = final_p.mode_probabilities[idx];
      }
    }
    if (!r.guard.reason.empty()) final_p.chain_of_thought += "\n\nSafety guard: " + r.guard.reason;
  } else {
    if (previous) r.guard.previous_mode = previous->mode;
    r.guard.original_mode = r.guard.final_mode = final_p.mode;
  }
  sw.Record("guard");
  // Only what goes to LTM has a label source there.
  r.label_source = use_ltm ? LabelSourceOf(r, final_p, im.cfg) : LabelSource::kPrediction;

  r.place_memories = std::move(pctx.place_memories);
  // The final event: STM (STMOnly, STM+LTM) and LTM (STM+LTM) with the
  // perception's scores and embeddings (now, or at Commit when deferred).
  r.final = std::move(final_p);
  DeferredStore d;
  d.ns = ns;
  d.command = event.command;
  d.store_stm = use_stm;
  d.store_ltm = use_ltm;
  d.text_embedding = std::move(text_emb);
  d.image_embedding = std::move(image_emb);
  d.frame_set = std::move(frame_set);
  d.place_memories = r.place_memories;
  d.previous_mode = previous;
  d.cycles_so_far = state.cycles;
  d.degraded = r.degraded;
  if (opts.defer_store) {
    d.stm = std::move(pctx.stm);
    r.deferred = std::move(d);
  } else {
    if (use_stm || use_ltm) LOCOMEM_RETURN_IF_ERROR(StoreFinal(*im.memory, d, mopts, r, event.timestamp));
    if (condition != Condition::kNoMem) sw.Record("store");
    im.sessions->Complete(event.session_id, AsPrevious(r));
  }
  r.timings.push_back({"total", std::chrono::duration<double, std::milli>(Clock::now() - start).count()});
  return r;
}

}  // namespace locomem::agent
