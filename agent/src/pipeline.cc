// The per-event pipeline of docs/METHOD.md (see pipeline.h for the contract).
#include "locomem/agent/pipeline.h"

#include <algorithm>
#include <functional>

#include "decision_builder.h"
#include "locomem/agent/place_descriptor.h"
#include "locomem/agent/speech/heard_perception.h"
#include "locomem/ids.h"
#include "memory_judgement.h"
#include "place_recall.h"
#include "session_table.h"
#include "site_model_cache.h"
#include "text_util.h"

namespace locomem::agent {
namespace {

using Clock = std::chrono::steady_clock;
using detail::SessionState;
using detail::SessionTable;

/// Memory failures that mean "memory is down": the pipeline degrades to NoMem.
bool IsUnreachable(const Status& s) {
  return s.code() == StatusCode::kUnavailable || s.code() == StatusCode::kDeadlineExceeded;
}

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

/// Marks `r` degraded (memory or embedders unreachable); the first reason is kept.
void MarkDegraded(PredictionResult& r, const std::string& reason) {
  r.degraded = true;
  if (r.fallback_reason.empty()) r.fallback_reason = reason;
}

std::string UnreachableReason(const char* what, const Status& s) {
  return std::string("memory unreachable (") + what + "): " + s.ToString();
}

/// A backend that delegated (FallbackBackend) names the one that answered:
/// it becomes the result's backend (the one that produced `final`), and its reason is added to the result's.
/// The output's evidence and model ids become the result's too.
void NoteAnswerer(const PerceptionOutput& out, std::string_view called, PredictionResult& r) {
  r.backend = out.answered_by.empty() ? std::string(called) : out.answered_by;
  r.evidence = out.evidence;
  r.model_id = out.model_id;
  r.calibration_model_id = out.calibration_model_id;
  if (out.fallback_reason.empty()) return;
  if (r.fallback_reason.empty()) {
    r.fallback_reason = out.fallback_reason;
  } else if (r.fallback_reason.find(out.fallback_reason) == std::string::npos) {
    r.fallback_reason += "; " + out.fallback_reason;
  }
}

/// Place recall (PipelineConfig::place_top_k): the store ranks by composite
/// score, so ask for three times as many and keep the best by set
/// similarity. Memory down degrades the event (as every memory step does);
/// any other failure of this extra read only loses the place evidence.
void RecallPlaces(memory::MemoryBackend& mem, const std::string& ns, const std::vector<float>& text_emb,
                  const std::vector<float>& image_emb, const std::vector<float>& frame_set, double timestamp,
                  int top_k, const memory::CallOptions& mopts, std::vector<LtmHit>& out,
                  PredictionResult& r) {
  const LtmQuery q = PlaceRecallQuery(ns, text_emb, image_emb, frame_set, timestamp, top_k);
  auto hits = mem.QueryLtm(q, mopts);
  if (!hits.ok()) {
    if (IsUnreachable(hits.status())) {
      MarkDegraded(r, UnreachableReason("place recall", hits.status()));
    } else if (r.fallback_reason.empty()) {
      r.fallback_reason = "place recall failed, no place memory used: " + hits.status().ToString();
    }
    return;
  }
  out = std::move(hits).value();
  KeepBestPlaces(out, top_k);
}

/// What the session record remembers of a final result.
PreviousMode AsPrevious(const PredictionResult& r) {
  return {r.final.mode, r.final.scores.confidence, r.timestamp};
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

double Clarity(const Scores& s, const PipelineConfig& cfg) {
  return cfg.clarity_w_vagueness * (1.0 - s.vagueness) + cfg.clarity_w_discrepancy * (1.0 - s.discrepancy) +
         cfg.clarity_w_confidence * s.confidence;
}

double ClarityThreshold(std::int64_t cycles_so_far, const PipelineConfig& cfg) {
  const double cycles = static_cast<double>(std::max<std::int64_t>(0, cycles_so_far));
  return std::min(cfg.threshold_max, cfg.threshold_base + cfg.threshold_step * cycles);
}

namespace {

/// The working state of one Predict call, handed from step to step. Built in
/// place (the stopwatch writes into `r`).
struct EventRun {
  EventRun(const RequestOptions& o, const Event& e) : opts(o), event(e), sw(r.timings) {}
  const RequestOptions& opts;
  const Event& event;
  const DeferredStore* replay = nullptr;
  PerceptionBackend* backend = nullptr;
  Condition condition = Condition::kStmLtm;
  bool memory_known_down = false;  ///< RequestOptions::memory_unreachable downgraded the event
  bool guard_on = true;
  std::string ns;
  bool use_stm = false;
  bool use_ltm = false;
  memory::CallOptions mopts;
  SessionState state;
  PerceptionContext pctx;
  std::vector<float> text_emb, image_emb, frame_set;
  Perception final_p;
  std::optional<PreviousMode> previous;
  PredictionResult r;
  Stopwatch sw;

  /// Memory went down mid-event: the rest runs as NoMem.
  void MemoryDown(const Status& s, const char* what) {
    MarkDegraded(r, UnreachableReason(what, s));
    use_stm = use_ltm = false;
  }
};

}  // namespace

struct Pipeline::Impl {
  PipelineConfig cfg;
  std::shared_ptr<PerceptionBackend> backend;
  std::shared_ptr<TextEmbedder> text_embedder;
  std::shared_ptr<ImageEmbedder> image_embedder;
  std::shared_ptr<memory::MemoryBackend> memory;
  SafetyGuard guard;
  std::unique_ptr<SessionTable> sessions;
  mutable IdGenerator event_ids{"evt"};  ///< ids of events sent without one
  /// The namespaces' fitted fusion models stored in LTM (STM+LTM events).
  mutable SiteModelCache site_models;

  // The steps of Predict, in order (see pipeline.h); each reads and extends the run.
  Status Begin(EventRun& run, Event& event) const;
  Status ReadStm(EventRun& run) const;
  Status Embed(EventRun& run) const;
  void RecallPlaceMemories(EventRun& run) const;
  Status Perceive(EventRun& run) const;
  Status RefineWithLtm(EventRun& run) const;
  void Guard(EventRun& run) const;
  Status Store(EventRun& run) const;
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
Status StoreFinal(memory::MemoryBackend* mem, const DeferredStore& d, const memory::CallOptions& mopts,
                  PredictionResult& r, double timestamp, const RequestOptions& opts) {
  std::optional<memory::DecisionRecord> record;
  if (opts.decisions) record = BuildDecisionRecord(r, d, opts);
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
    auto added = record ? opts.decisions->AddLtmEventWithDecision(le, *record) : mem->AddLtmEvent(le, mopts);
    if (added.ok() && record) r.decision_sha256 = record->record_sha256;
    if (!added.ok()) {
      if (!IsUnreachable(added.status())) return added.status().WithContext("long-term memory store");
      MarkDegraded(r, UnreachableReason("ltm store", added.status()));
      return Status::Ok();
    }
  }
  if (record && !d.store_ltm) RecordAlone(*opts.decisions, *record, r);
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
    if (Status s = mem->AppendStm(r.session_id, e, mopts); !s.ok()) {
      if (!IsUnreachable(s)) return s.WithContext("short-term memory append");
      MarkDegraded(r, UnreachableReason("stm append", s));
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
  if (d.store_stm || d.store_ltm || opts.decisions) {
    const memory::CallOptions mopts{opts.deadline};
    LOCOMEM_RETURN_IF_ERROR(StoreFinal(im.memory.get(), d, mopts, result, result.timestamp, opts));
  }
  im.sessions->Complete(result.session_id, AsPrevious(result));
  result.deferred.reset();
  return Status::Ok();
}

/// Step 1: validation, the event id, the memory condition (downgraded to
/// NoMem when the caller knows memory is down), the session's counters.
Status Pipeline::Impl::Begin(EventRun& run, Event& event) const {
  const RequestOptions& opts = run.opts;
  LOCOMEM_RETURN_IF_ERROR(ValidateEvent(event));
  for (int i = 0; i < kFrameCount; ++i) {
    if (event.frames.frames[static_cast<std::size_t>(i)].empty()) {
      return InvalidArgument("frame " + std::to_string(i + 1) + " of 9 is missing (decode the frames first)");
    }
  }
  run.backend = opts.backend ? opts.backend.get() : backend.get();
  if (!run.backend) return FailedPrecondition("pipeline has no perception backend");
  run.replay = opts.replay;
  if (event.event_id.empty()) event.event_id = event_ids.Next();

  run.condition = opts.condition.value_or(cfg.condition);
  run.memory_known_down = opts.memory_unreachable && run.condition != Condition::kNoMem;
  if (run.memory_known_down) run.condition = Condition::kNoMem;
  run.guard_on = opts.guard_enabled.value_or(cfg.guard_enabled);
  run.ns = (opts.ns && !opts.ns->empty()) ? *opts.ns : cfg.ns;
  if (opts.deadline && Clock::now() >= *opts.deadline) {
    return DeadlineExceeded("the request deadline expired before the pipeline started");
  }
  run.use_stm = run.condition != Condition::kNoMem;
  run.use_ltm = run.condition == Condition::kStmLtm;
  const bool recorded = opts.replay != nullptr && opts.replay->recorded;
  if ((run.use_stm || run.use_ltm) && !memory && !recorded) {
    return FailedPrecondition("pipeline has no memory backend; only the nomem condition is available");
  }
  if (run.use_ltm && (!text_embedder || !image_embedder)) {
    return FailedPrecondition(
        "pipeline has no embedders; the stm+ltm condition needs text and image embedders");
  }

  PredictionResult& r = run.r;
  r.event_id = event.event_id;
  r.session_id = event.session_id;
  r.heard = event.heard;
  r.timestamp = event.timestamp;
  r.condition = run.condition;
  r.backend = std::string(run.backend->name());
  run.mopts = memory::CallOptions{opts.deadline};
  run.state = sessions->Get(event.session_id);
  if (run.replay) {
    // Same inputs as the first run of this event (nothing was stored since).
    run.state.cycles = run.replay->cycles_so_far;
    run.state.last = run.replay->previous_mode;
    run.use_stm = run.use_stm && run.replay->store_stm;
    run.use_ltm = run.use_ltm && run.replay->store_ltm;
    r.degraded = run.replay->degraded;
  }
  run.pctx.deadline = opts.deadline;
  run.pctx.ns = run.ns;
  run.sw.Restart();
  return Status::Ok();
}

/// Step 2: STM as of this event's capture time (before this event is appended).
Status Pipeline::Impl::ReadStm(EventRun& run) const {
  if (!run.use_stm) return Status::Ok();
  const Event& event = run.event;
  if (run.replay) {
    run.pctx.stm = run.replay->stm;
    return Status::Ok();
  }
  auto stm = memory->GetStmContext(event.session_id, event.timestamp, run.mopts);
  if (stm.ok()) {
    run.pctx.stm = std::move(stm).value();
    // The session's earlier events may have been served by another replica
    // (a failover, a load balancer): the STM's count of them carries the
    // clarity threshold's cycle over. Here it never exceeds the own count.
    run.state.cycles = std::max(run.state.cycles, run.pctx.stm.session_events);
    // The STM append at the end would refuse an event older than the
    // session's newest entry, but only after perception and an LTM query
    // (which reinforces its hits). Refusing it here, before any work,
    // keeps a rejected event free of side effects.
    if (run.pctx.stm.newest_timestamp && event.timestamp < *run.pctx.stm.newest_timestamp) {
      return FailedPrecondition("timestamp goes backwards in session '" + event.session_id + "': " +
                                std::to_string(event.timestamp) + " is older than its newest event at " +
                                std::to_string(*run.pctx.stm.newest_timestamp));
    }
  } else if (IsUnreachable(stm.status())) {
    run.MemoryDown(stm.status(), "stm read");
  } else {
    return stm.status().WithContext("short-term memory");
  }
  run.sw.Record("stm_read");
  return Status::Ok();
}

/// Step 3a: embeddings of the command and the frames (only LTM uses them).
Status Pipeline::Impl::Embed(EventRun& run) const {
  if (!run.use_ltm) return Status::Ok();
  if (run.replay) {
    run.text_emb = run.replay->text_embedding;
    run.image_emb = run.replay->image_embedding;
    run.frame_set = run.replay->frame_set;
    return Status::Ok();
  }
  const Event& event = run.event;
  // The frame set is described once: the image embedder may pool it.
  run.frame_set = DescribeFrameSet(event.frames);
  auto te = text_embedder->Embed(event.command);
  auto ie = te.ok() ? image_embedder->EmbedDescribed(event.frames, run.frame_set)
                    : Result<std::vector<float>>(te.status());
  if (!te.ok() || !ie.ok()) {
    const Status s = te.ok() ? ie.status() : te.status();
    if (!IsUnreachable(s)) return s.WithContext("embedding");
    MarkDegraded(run.r, "embedder unreachable, long-term memory skipped: " + s.ToString());
    run.use_ltm = false;
    run.frame_set.clear();
  } else {
    run.text_emb = std::move(te).value();
    run.image_emb = std::move(ie).value();
  }
  run.sw.Record("embed");
  return Status::Ok();
}

/// Step 3b: place recall, what happened where the frames looked like these.
/// A read that reinforces nothing (it runs on every event); the refinement
/// query is the retrieval that counts.
void Pipeline::Impl::RecallPlaceMemories(EventRun& run) const {
  if (run.replay) {
    run.pctx.place_memories = run.replay->place_memories;
    run.pctx.fusion_model = run.replay->fusion_model;
    run.pctx.frame_set = run.replay->frame_set;
    return;
  }
  if (!run.use_ltm || cfg.place_top_k <= 0 || run.frame_set.empty()) return;
  RecallPlaces(*memory, run.ns, run.text_emb, run.image_emb, run.frame_set, run.event.timestamp,
               cfg.place_top_k, run.mopts, run.pctx.place_memories, run.r);
  RedactUnreadable(run.pctx.place_memories, run.opts);
  if (run.r.degraded) {
    run.use_stm = run.use_ltm = false;
  } else {
    // The site's fitted fusion model, and the frame set its frame classifier reads.
    run.pctx.fusion_model = site_models.Get(*memory, run.ns, run.mopts);
    run.pctx.frame_set = run.frame_set;
  }
  run.sw.Record("place_recall");
}

/// Step 4: perception with the STM context and the recalled places, then
/// clarity against the session's threshold.
Status Pipeline::Impl::Perceive(EventRun& run) const {
  PredictionResult& r = run.r;
  run.sw.Restart();
  auto perceived = run.backend->Perceive(run.event, run.pctx);
  if (!perceived.ok()) return perceived.status().WithContext("perception (" + r.backend + ")");
  LOCOMEM_RETURN_IF_ERROR(
      ValidatePerception(perceived->perception).WithContext("perception (" + r.backend + ")"));
  run.sw.Record("perceive");
  NoteAnswerer(*perceived, run.backend->name(), r);
  r.initial = perceived->perception;
  // A poorly heard command is a vague one (before clarity is judged).
  speech::ApplyHearing(r.initial, run.event.heard);
  r.llm_tokens += perceived->usage.total();
  r.clarity = Clarity(r.initial.scores, cfg);
  r.threshold = ClarityThreshold(run.state.cycles, cfg);
  run.final_p = r.initial;
  return Status::Ok();
}

/// Step 5: in STM+LTM, when clarity is at or below the threshold or
/// remembered scenes disagree, LTM query and refinement.
Status Pipeline::Impl::RefineWithLtm(EventRun& run) const {
  PredictionResult& r = run.r;
  const Event& event = run.event;
  const bool conflict = MemoryConflict(run.pctx.place_memories, r.initial.mode, cfg);
  if (!run.use_ltm || !(r.clarity <= r.threshold || conflict)) return Status::Ok();
  if (!run.replay) {
    // The store refuses an id it holds only at step 7, after this query
    // reinforced its hits: refuse such an event here, before it changes anything.
    if (auto held = memory->GetLtmEvent(event.event_id, run.mopts); held.ok()) {
      return Status(StatusCode::kAlreadyExists,
                    "long-term memory store: id '" + event.event_id + "' already exists");
    }
  }
  r.refine_reason = r.clarity <= r.threshold ? "clarity" : "memory conflict";
  Result<std::vector<LtmHit>> hits = std::vector<LtmHit>{};
  if (run.replay && run.replay->recorded) {
    // A decision replay answers with what LTM answered then.
    if (!run.replay->retrieved) {
      r.fallback_reason = "replay: the recorded run did not query long-term memory here";
      return Status::Ok();
    }
    hits = *run.replay->retrieved;
  } else {
    hits = memory->QueryLtm(
        RetrievalQuery(run.ns, run.text_emb, run.image_emb, run.frame_set, r.initial.scores.discrepancy,
                       cfg.ltm_top_k, event.timestamp, run.opts.reinforce_ltm.value_or(true)),
        run.mopts);
  }
  run.sw.Record("ltm_query");
  if (!hits.ok()) {
    if (!IsUnreachable(hits.status())) return hits.status().WithContext("long-term memory");
    run.MemoryDown(hits.status(), "ltm query");
    return Status::Ok();
  }
  r.retrieved = std::move(hits).value();
  RedactUnreadable(r.retrieved, run.opts);
  auto refined = run.backend->Refine(event, run.pctx, r.retrieved, r.initial);
  if (refined.ok()) {
    if (Status v = ValidatePerception(refined->perception); !v.ok()) {
      r.fallback_reason = "refinement returned an invalid record, initial perception kept: " + v.ToString();
    } else {
      run.final_p = refined->perception;
      speech::ApplyHearing(run.final_p, event.heard);
      r.refined = true;
      NoteAnswerer(*refined, run.backend->name(), r);
    }
    r.llm_tokens += refined->usage.total();
  } else {
    r.fallback_reason = "refinement failed, initial perception kept: " + refined.status().ToString();
  }
  run.sw.Record("refine");
  return Status::Ok();
}

/// Step 6: the safety guard against the worker's last mode inside the
/// window: the newest STM entry, or the pipeline's own record when STM is not
/// used (NoMem, degraded). Then the label source of what goes to LTM.
void Pipeline::Impl::Guard(EventRun& run) const {
  PredictionResult& r = run.r;
  Perception& final_p = run.final_p;
  run.previous = run.replay ? run.replay->previous_mode
                            : GuardPrevious(run.condition != Condition::kNoMem && !r.degraded, run.pctx.stm,
                                            run.state.last, run.event.timestamp, cfg.guard_window_seconds);
  if (run.guard_on) {
    r.guard = guard.Check(run.previous, final_p);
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
    if (run.previous) r.guard.previous_mode = run.previous->mode;
    r.guard.original_mode = r.guard.final_mode = final_p.mode;
  }
  run.sw.Record("guard");
  // Only what goes to LTM has a label source there.
  r.label_source = run.use_ltm ? LabelSourceOf(r, final_p, cfg) : LabelSource::kPrediction;
}

/// Step 7: the final event into STM (STMOnly, STM+LTM) and LTM (STM+LTM)
/// with the perception's scores and embeddings, now or at Commit when deferred.
Status Pipeline::Impl::Store(EventRun& run) const {
  PredictionResult& r = run.r;
  if (run.memory_known_down) MarkDegraded(r, "memory store unreachable: answered without memory (NoMem)");
  r.place_memories = std::move(run.pctx.place_memories);
  r.final = std::move(run.final_p);
  r.decided_at = WallSeconds();
  DeferredStore d;
  d.ns = run.ns;
  d.command = run.event.command;
  d.store_stm = run.use_stm;
  d.store_ltm = run.use_ltm;
  d.text_embedding = std::move(run.text_emb);
  d.image_embedding = std::move(run.image_emb);
  d.frame_set = std::move(run.frame_set);
  d.place_memories = r.place_memories;
  d.fusion_model = run.pctx.fusion_model;
  d.previous_mode = run.previous;
  d.cycles_so_far = run.state.cycles;
  d.degraded = r.degraded;
  if (run.opts.decision_context.keep_inputs != memory::KeepInputs::kNone && !run.opts.defer_store)
    d.stm = run.pctx.stm;  // the replay context of a record that keeps its inputs
  if (run.opts.defer_store) {
    d.stm = std::move(run.pctx.stm);
    r.deferred = std::move(d);
    return Status::Ok();
  }
  if (run.use_stm || run.use_ltm || run.opts.decisions)
    LOCOMEM_RETURN_IF_ERROR(StoreFinal(memory.get(), d, run.mopts, r, run.event.timestamp, run.opts));
  if (run.condition != Condition::kNoMem) run.sw.Record("store");
  sessions->Complete(run.event.session_id, AsPrevious(r));
  return Status::Ok();
}

Result<PredictionResult> Pipeline::Predict(Event event, const RequestOptions& opts) {
  const auto start = Clock::now();
  const Impl& im = *impl_;
  EventRun run(opts, event);
  LOCOMEM_RETURN_IF_ERROR(im.Begin(run, event));
  LOCOMEM_RETURN_IF_ERROR(im.ReadStm(run));
  LOCOMEM_RETURN_IF_ERROR(im.Embed(run));
  im.RecallPlaceMemories(run);
  LOCOMEM_RETURN_IF_ERROR(im.Perceive(run));
  LOCOMEM_RETURN_IF_ERROR(im.RefineWithLtm(run));
  im.Guard(run);
  LOCOMEM_RETURN_IF_ERROR(im.Store(run));
  run.r.timings.push_back({"total", std::chrono::duration<double, std::milli>(Clock::now() - start).count()});
  return std::move(run.r);
}

}  // namespace locomem::agent
