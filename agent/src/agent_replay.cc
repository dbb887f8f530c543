// Agent::Replay: a stored decision run again from its kept inputs and its
// replay context (docs/DECISIONS.md, Replay).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "decision_builder.h"
#include "locomem/agent/agent.h"
#include "locomem/agent/frames.h"
#include "locomem/agent/speech/hearing.h"
#include "locomem/digest.h"
#include "replay_context.h"

namespace locomem::agent {
namespace {

/// The kept bytes must be the ones the record names.
Status CheckHashes(const memory::DecisionRecord& r, const memory::DecisionInputs& in) {
  auto check = [&](const std::string& bytes, const std::string& expected, const char* what) -> Status {
    if (expected.empty() && bytes.empty()) return Status::Ok();
    if (Sha256Hex(bytes) != expected)
      return DataLoss("event '" + r.event_id + "': the kept " + what + " do not match the record's " + what +
                      " hash (altered after the answer)");
    return Status::Ok();
  };
  LOCOMEM_RETURN_IF_ERROR(check(in.grid, r.grid_sha256, "grid bytes"));
  LOCOMEM_RETURN_IF_ERROR(check(in.audio, r.audio_sha256, "audio bytes"));
  return check(in.context, r.memory_sha256, "replay context");
}

Result<Frames> DecodeKept(const std::string& grid, const ReplayContext& ctx) {
  FrameLimits limits;
  limits.working_side = ctx.frame_working_side;
  if (ctx.frame_sizes.empty()) return DecodeGrid(grid, limits);
  std::vector<std::string> frames;
  std::size_t at = 0;
  for (const std::int64_t n : ctx.frame_sizes) {
    if (n < 0 || at + static_cast<std::size_t>(n) > grid.size())
      return DataLoss("replay context: the frame sizes exceed the kept bytes");
    frames.push_back(grid.substr(at, static_cast<std::size_t>(n)));
    at += static_cast<std::size_t>(n);
  }
  return DecodeFrames(frames, limits);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

/// The differences between the stored record and the replay's.
void Compare(const memory::DecisionRecord& stored, const memory::DecisionRecord& replayed, double tolerance,
             ReplayOutcome& out) {
  auto differ = [&](std::string what) { out.differences.push_back(std::move(what)); };
  for (const auto& s : stored.evidence) {
    const std::string name(memory::EvidenceSourceName(s.source));
    const auto it = std::find_if(replayed.evidence.begin(), replayed.evidence.end(),
                                 [&](const memory::SourceDistribution& r) { return r.source == s.source; });
    if (it == replayed.evidence.end()) {
      differ("evidence " + name + ": absent from the replay");
      continue;
    }
    double worst = 0.0;
    std::size_t at = 0;
    for (std::size_t m = 0; m < s.p.size(); ++m) {
      const double d = std::fabs(s.p[m] - it->p[m]);
      if (d > worst) worst = d, at = m;
    }
    out.max_probability_difference = std::max(out.max_probability_difference, worst);
    if (worst > tolerance) {
      const Mode mode = ModeAt(static_cast<int>(at));
      differ("evidence " + name + ": " + std::string(ModeName(mode)) + " " + Num(s.p[at]) + " -> " +
             Num(it->p[at]) + " (differs by " + Num(worst) + ")");
    }
  }
  for (const auto& r : replayed.evidence) {
    const bool known = std::any_of(stored.evidence.begin(), stored.evidence.end(),
                                   [&](const memory::SourceDistribution& s) { return s.source == r.source; });
    if (!known)
      differ("evidence " + std::string(memory::EvidenceSourceName(r.source)) + ": only in the replay");
  }
  const double dp = std::fabs(stored.final_probability - replayed.final_probability);
  out.max_probability_difference = std::max(out.max_probability_difference, dp);
  if (stored.final_mode != replayed.final_mode) {
    differ("final mode: " + std::string(ModeName(stored.final_mode)) + " -> " +
           std::string(ModeName(replayed.final_mode)));
  } else if (dp > tolerance) {
    differ("final probability: " + Num(stored.final_probability) + " -> " + Num(replayed.final_probability));
  }
  if (stored.original_mode != replayed.original_mode)
    differ("mode before the guard: " + std::string(ModeName(stored.original_mode)) + " -> " +
           std::string(ModeName(replayed.original_mode)));
  if (stored.guard != replayed.guard)
    differ("guard: " + std::string(memory::GuardActionName(stored.guard)) + " -> " +
           std::string(memory::GuardActionName(replayed.guard)));
  if (stored.needs_confirmation != replayed.needs_confirmation)
    differ(std::string("needs_confirmation: ") + (stored.needs_confirmation ? "true" : "false") + " -> " +
           (replayed.needs_confirmation ? "true" : "false"));
  if (stored.refined != replayed.refined)
    differ(std::string("refined: ") + (stored.refined ? "true" : "false") + " -> " +
           (replayed.refined ? "true" : "false"));
}

/// Whether the kept audio is heard again: the record's words came from
/// PocketSphinx, which hears the same audio the same way every time, and
/// this agent recognises with it. An LLM recogniser's transcript is not
/// reproducible bit for bit, so such a record replays with the words it
/// recorded (as one without kept audio does).
bool HearsAgain(const memory::DecisionRecord& record, const memory::DecisionInputs& inputs,
                const speech::SpeechConfig& speech, const speech::SpeechRecognizer* recognizer) {
  const std::string_view pocketsphinx = speech::RecognizerKindName(speech::RecognizerKind::kPocketSphinx);
  return !inputs.audio.empty() && record.input != memory::CommandInput::kText && recognizer != nullptr &&
         speech.recognizer == speech::RecognizerKind::kPocketSphinx && record.recognizer == pocketsphinx;
}

/// What hearing the kept audio again changed in the words.
void CompareHearing(const memory::DecisionRecord& stored, const HeardCommand& heard, double tolerance,
                    ReplayOutcome& out) {
  if (heard.transcript != stored.transcript)
    out.differences.push_back("transcript: '" + stored.transcript + "' -> '" + heard.transcript + "'");
  if (std::fabs(heard.confidence - stored.asr_confidence) > tolerance)
    out.differences.push_back("asr confidence: " + Num(stored.asr_confidence) + " -> " +
                              Num(heard.confidence));
}

}  // namespace

Result<ReplayOutcome> Agent::Replay(const memory::DecisionRecord& record,
                                    const memory::DecisionInputs& inputs, const ReplayOptions& options) {
  LOCOMEM_RETURN_IF_ERROR(CheckHashes(record, inputs));
  if (inputs.context.empty())
    return FailedPrecondition("event '" + record.event_id +
                              "': its inputs were kept without a replay context (an older store); it "
                              "cannot be replayed");
  // An LLM does not answer the same twice: only the local backend's decisions replay.
  // The record keeps the answering backend's name (PerceptionBackend::name()).
  const auto pipeline = pipelines_.find(BackendKind::kLocal);
  if (BackendKindFromName(record.backend) != BackendKind::kLocal || pipeline == pipelines_.end())
    return FailedPrecondition("event '" + record.event_id + "' was answered by the '" + record.backend +
                              "' backend; only the local backend's answers replay (an LLM's answer is not "
                              "reproducible bit for bit)");
  LOCOMEM_ASSIGN_OR_RETURN(ReplayContext ctx, DecodeReplayContext(inputs.context));
  ctx.memory.fusion_model = options.site_model;

  Event event;
  event.event_id = record.event_id;
  event.session_id = record.session_id;
  event.timestamp = record.capture_time;
  event.command = record.command;
  ReplayOutcome out;
  if (HearsAgain(record, inputs, cfg_.speech, recognizer_.get())) {
    // As the service heard it: a spoken command, or audio beside a text
    // command (the text wins, the hearing is noted).
    if (record.input == memory::CommandInput::kSpeech) event.command.clear();
    LOCOMEM_RETURN_IF_ERROR(
        speech::Hear(event, inputs.audio, *recognizer_, cfg_.speech.limits, {})
            .WithContext("event '" + record.event_id + "': hearing the kept audio again"));
    CompareHearing(record, *event.heard, options.tolerance, out);
  } else if (record.input != memory::CommandInput::kText) {
    HeardCommand heard;
    heard.transcript = record.transcript;
    heard.confidence = record.asr_confidence;
    heard.recognizer = record.recognizer;
    heard.is_command = record.input == memory::CommandInput::kSpeech;
    event.heard = std::move(heard);
  }
  LOCOMEM_ASSIGN_OR_RETURN(event.frames, DecodeKept(inputs.grid, ctx));

  RequestOptions request;
  request.condition = ConditionOfRecord(record.condition);
  // "not run" with a previous mode at hand: the guard was off for the event.
  request.guard_enabled = !(record.guard == memory::GuardAction::kNotRun && record.previous_mode);
  request.ns = ctx.memory.ns;
  request.replay = &ctx.memory;
  request.defer_store = true;  // a replay stores nothing
  LOCOMEM_ASSIGN_OR_RETURN(PredictionResult result, pipeline->second->Predict(std::move(event), request));

  out.replayed = BuildDecisionRecord(result, *result.deferred, request);
  out.replayed.principal = record.principal;
  out.replayed.received_at = record.received_at;
  Compare(record, out.replayed, options.tolerance, out);
  if (result.fallback_reason.rfind("replay:", 0) == 0) out.differences.push_back(result.fallback_reason);
  return out;
}

}  // namespace locomem::agent
