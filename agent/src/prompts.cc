#include "prompts.h"

#include "text_util.h"

namespace locomem::agent::prompts {
namespace {

std::string Text(std::string_view version, std::string_view name) {
  return std::string(PromptText(std::string(version) + "/" + std::string(name)));
}

std::string FrameSize(const Event& e) {
  // The size the model sees: the frames as received, not the working copy.
  const int w = e.frames.source_frame_width > 0 ? e.frames.source_frame_width : e.frames.frame_width();
  const int h = e.frames.source_frame_height > 0 ? e.frames.source_frame_height : e.frames.frame_height();
  return std::to_string(w) + "x" + std::to_string(h) + " px";
}

std::vector<std::pair<std::string, std::string>> EventVars(const Event& e, const PerceptionContext& ctx) {
  return {{"command", e.command},
          {"timestamp", text::FormatNumber(e.timestamp, 3)},
          {"frame_size", FrameSize(e)},
          {"stm_context", StmContextText(ctx.stm)},
          {"place_context", PlaceContextText(ctx.place_memories)}};
}

std::string_view HowKnown(const LtmEvent& e) {
  if (e.confirmed_mode) return "confirmed";
  return e.label_source == LabelSource::kSelfLabelled ? "self-labelled" : "predicted";
}

std::string ScoresText(const Scores& s) {
  return "confidence " + text::FormatNumber(s.confidence) + ", vagueness " + text::FormatNumber(s.vagueness) +
         ", discrepancy " + text::FormatNumber(s.discrepancy) + ", importance " +
         text::FormatNumber(s.importance);
}

}  // namespace

bool HasVersion(std::string_view version) {
  for (const char* name : {"system", "perceive_user", "refine_user", "repair"}) {
    if (Text(version, name).empty()) return false;
  }
  return true;
}

std::string System(std::string_view version) {
  return Text(version, "system");
}

std::string StmContextText(const StmContext& stm) {
  std::string out;
  if (!stm.lines.empty()) {
    for (const std::string& l : stm.lines) out += "- " + l + "\n";
  } else {
    for (const StmEntry& e : stm.entries) {
      out += "- At " + text::FormatNumber(e.timestamp, 3) + ": " + std::string(ModeName(e.mode)) + " in a " +
             e.environment + " environment, interacting with a " + e.primary_object + "\n";
    }
  }
  if (out.empty()) return "(none: no recent events)";
  out.pop_back();
  return out;
}

std::string LtmContextText(const std::vector<LtmHit>& hits) {
  std::string out;
  int i = 0;
  for (const LtmHit& h : hits) {
    const LtmEvent& e = h.event;
    out += std::to_string(++i) + ". " + std::string(ModeName(e.effective_mode()));
    if (e.confirmed_mode) out += " (confirmed)";
    out += ": " + (e.summary.empty() ? std::string("(no summary)") : e.summary);
    if (!e.command.empty()) out += " Command was: \"" + e.command + "\".";
    out += " [composite " + text::FormatNumber(h.composite) + ", similarity " +
           text::FormatNumber(h.similarity) + "; " + ScoresText(e.scores) + "]\n";
  }
  if (out.empty()) return "(none: no similar past events)";
  out.pop_back();
  return out;
}

std::string PlaceContextText(const std::vector<LtmHit>& places) {
  std::string out;
  int i = 0;
  for (const LtmHit& h : places) {
    const LtmEvent& e = h.event;
    if (!e.confirmed_mode && e.label_source == LabelSource::kGuardOverride) continue;
    out += std::to_string(++i) + ". " + std::string(ModeName(e.effective_mode())) + " (" +
           std::string(HowKnown(e)) + "; frames similarity " + text::FormatNumber(h.image_similarity) +
           "): " + (e.summary.empty() ? std::string("(no summary)") : e.summary) + "\n";
  }
  if (out.empty()) return "(none: no remembered scene looks like this one)";
  out.pop_back();
  return out;
}

std::string InitialText(const Perception& p) {
  return "- mode: " + std::string(ModeName(p.mode)) + "\n- scores: " + ScoresText(p.scores) +
         "\n- summary: " + p.short_summary + "\n- reasoning: " + p.chain_of_thought;
}

std::string PerceiveUser(std::string_view version, const Event& event, const PerceptionContext& ctx) {
  return text::FillTemplate(Text(version, "perceive_user"), EventVars(event, ctx));
}

std::string RefineUser(std::string_view version, const Event& event, const PerceptionContext& ctx,
                       const std::vector<LtmHit>& ltm, const Perception& initial) {
  auto vars = EventVars(event, ctx);
  vars.emplace_back("ltm_context", LtmContextText(ltm));
  vars.emplace_back("initial", InitialText(initial));
  return text::FillTemplate(Text(version, "refine_user"), vars);
}

std::string Repair(std::string_view version, std::string_view error) {
  return text::FillTemplate(Text(version, "repair"), {{"error", std::string(error)}});
}

}  // namespace locomem::agent::prompts
