#include "record.h"

#include <cctype>
#include <cstdio>
#include <string>

namespace locomem::agent::local {
namespace {

std::string Num(double v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string Join(const std::vector<std::string>& parts, std::string_view sep) {
  std::string out;
  for (const auto& p : parts) {
    if (!out.empty()) out += sep;
    out += p;
  }
  return out;
}

const char* PrimaryObject(Mode m, const VisualEvidence& vis) {
  switch (m) {
    case Mode::kConstructionLadderDown:
    case Mode::kConstructionLadderUp:
      return "construction ladder";
    case Mode::kVerticalLadderDown:
    case Mode::kVerticalLadderUp:
      return "vertical ladder";
    case Mode::kStairAscension:
    case Mode::kStairDescension:
      return "staircase";
    case Mode::kLowSpace:
      return vis.hazard_overhead ? "hazard-striped overhead beam" : "low overhead structure";
    case Mode::kSittingDown:
    case Mode::kStandingUp:
      return "seat or low work position";
    case Mode::kSteppingOverBox:
      return "box on the floor";
    case Mode::kSteppingOverPipe:
      return "pipes on the floor";
    case Mode::kLevelGround:
      return "walkway floor";
  }
  return "walkway floor";
}

const char* Spatial(Mode m) {
  switch (m) {
    case Mode::kConstructionLadderUp:
    case Mode::kVerticalLadderUp:
      return "ladder directly in front, worker moving up it";
    case Mode::kConstructionLadderDown:
    case Mode::kVerticalLadderDown:
      return "worker at or on the ladder, moving down it";
    case Mode::kStairAscension:
      return "stairs ahead and rising";
    case Mode::kStairDescension:
      return "stairs ahead and descending below";
    case Mode::kLowSpace:
      return "low obstruction overhead, worker passing beneath it";
    case Mode::kSittingDown:
      return "worker lowering onto a seat or low position";
    case Mode::kStandingUp:
      return "worker rising from a seated position";
    case Mode::kSteppingOverBox:
    case Mode::kSteppingOverPipe:
      return "obstacle on the floor directly ahead";
    case Mode::kLevelGround:
      return "open floor ahead";
  }
  return "open floor ahead";
}

/// The frames' own evidence as the model weighs it: the hand-written cues
/// and the site's frame classifier.
ModeDist FramesAlone(const EvidenceBundle& b) {
  if (b.model == nullptr) return b.vis->probabilities;
  const ModeDist classifier = b.frame_model != nullptr ? *b.frame_model : Uniform();
  return SoftmaxAt(
      FramesLogits(b.vis->probabilities, classifier, std::max(1e-6, b.model->weight(FusionTerm::kFrameCues)),
                   b.model->weight(FusionTerm::kFrameModel), b.model->source_floor),
      1.0);
}

}  // namespace

Perception BuildPerception(const EvidenceBundle& b) {
  const CommandEvidence& cmd = *b.cmd;
  const VisualEvidence& vis = *b.vis;
  const StmEvidence& stm = *b.stm;
  const FusionResult& fu = *b.fused;
  Perception p;
  p.mode = fu.mode;
  p.scores = fu.scores;
  p.mode_probabilities.assign(fu.probabilities.begin(), fu.probabilities.end());
  p.environment = vis.environment.empty() ? "construction" : vis.environment;
  p.primary_object = PrimaryObject(fu.mode, vis);
  for (const auto& o : vis.scene_objects) {
    if (o != p.primary_object) p.secondary_objects.push_back(o);
  }
  p.spatial_relationship = Spatial(fu.mode);

  // ---- Chain of thought, in the sections of the LLM prompt ----
  std::string cot;
  cot += "Frame analysis: " + Join(vis.cues, "; ") + ". Frames alone suggest " + DescribeTop(FramesAlone(b)) +
         ".";
  if (b.place != nullptr && !b.place->voters.empty() && fu.place_influence > 0.0) {
    std::vector<std::string> named;
    for (const PlaceVoter& v : b.place->voters) {
      named.push_back(v.source + " '" + v.command + "' (" + std::string(ModeAbbreviation(v.mode)) +
                      ", frames " + Num(v.similarity) + ")");
    }
    std::string headline = b.place->headline;
    if (!headline.empty())
      headline[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(headline[0])));
    cot += " Place memory: " + headline + " (" + Join(named, "; ") + "); remembered scenes suggest " +
           DescribeTop(b.place->probabilities) + ", weight " + Num(fu.place_influence) + ".";
  }
  cot += "\n";
  cot += "Command interpretation: \"" + std::string(b.command.substr(0, 200)) + "\" — ";
  cot += cmd.cues.empty() ? std::string("no recognised locomotion words") : "cues " + Join(cmd.cues, ", ");
  cot += ". " + cmd.intent + (cmd.future_tense ? " (stated as an intention)" : "") +
         (cmd.repeated ? " (a repeat of earlier activity)" : "") +
         (cmd.negated ? " (a negated verb was discounted)" : "") + "; vagueness " + Num(fu.scores.vagueness) +
         ".\n";
  cot += "Discrepancy: frames and recent history point to " + std::string(ModeName(fu.context_mode)) +
         " while the command points to " + std::string(ModeName(ModeAt(ArgMax(cmd.probabilities)))) +
         "; discrepancy " + Num(fu.scores.discrepancy) + ".\n";
  cot += "Transition safety: ";
  if (stm.available) {
    cot += Join(stm.reasons, "; ");
    cot +=
        ". Transition " + std::string(ModeName(*stm.last_mode)) + " -> " + std::string(ModeName(fu.mode)) +
        (IsSafetyCritical(fu.mode) ? " is safety-critical; the exoskeleton must be ready" : " is routine") +
        ".\n";
  } else {
    cot += "no recent activity in short-term memory; judged on the command and frames only.\n";
  }
  if (b.ltm != nullptr) {
    cot += "Memory: ";
    if (b.ltm->voters == 0) {
      cot += "no similar past event was usable.\n";
    } else {
      cot += std::to_string(b.ltm->voters) + " similar past events (" +
             std::to_string(b.ltm->labelled_voters) + " labelled) suggest " +
             DescribeTop(b.ltm->probabilities) + ": " + Join(b.ltm->reasons, "; ") + ".\n";
    }
  }
  cot += "Decision: " + std::string(ModeName(fu.mode)) + " with probability " + Num(fu.scores.confidence) +
         " (candidates: " + DescribeTop(fu.probabilities, 3, 0.03) + "; fusion model " +
         (b.model != nullptr ? b.model->id : std::string("?")) + ").";
  if (fu.needs_confirmation) cot += " Needs confirmation: " + fu.confirmation_reason + ".";
  p.needs_confirmation = fu.needs_confirmation;
  p.confirmation_reason = fu.confirmation_reason;
  if (fu.conflict) {
    p.conflict = ModeConflict{fu.conflict->command_mode, fu.conflict->command_probability,
                              fu.conflict->scene_mode, fu.conflict->scene_probability};
  }
  p.chain_of_thought = std::move(cot);
  if (p.chain_of_thought.size() > 15000) p.chain_of_thought.resize(15000);

  p.short_summary = "Command \"" + std::string(b.command.substr(0, 120)) + "\"; " +
                    std::string(ModeName(fu.mode)) + " near " + p.primary_object +
                    "; key cues: " + (vis.cues.empty() ? "none" : vis.cues.front());
  if (p.short_summary.size() > 600) p.short_summary.resize(600);
  return p;
}

}  // namespace locomem::agent::local
