// YAML loading of AgentConfig (construction: agent_factory.cc).
#include "locomem/agent/agent_config.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>

namespace locomem::agent {
namespace {

/// Rejects keys of `node` outside `known` (typo protection).
Status CheckKeys(const YAML::Node& node, const std::string& where, const std::set<std::string>& known) {
  if (!node.IsMap()) return InvalidArgument(where + " must be a mapping");
  for (const auto& kv : node) {
    const std::string k = kv.first.as<std::string>();
    if (!known.count(k)) return InvalidArgument((where.empty() ? "" : where + ".") + k + ": unknown key");
  }
  return Status::Ok();
}

template <typename T>
Status Read(const YAML::Node& node, const char* key, const std::string& where, T& out) {
  const YAML::Node v = node[key];
  if (!v) return Status::Ok();
  try {
    out = v.as<T>();
  } catch (const YAML::Exception&) {
    return InvalidArgument((where.empty() ? "" : where + ".") + key + ": wrong type");
  }
  return Status::Ok();
}

Status ReadMs(const YAML::Node& node, const char* key, const std::string& where,
              std::chrono::milliseconds& out) {
  std::int64_t ms = out.count();
  LOCOMEM_RETURN_IF_ERROR(Read(node, key, where, ms));
  if (ms < 0) return InvalidArgument(where + "." + key + " must not be negative");
  out = std::chrono::milliseconds(ms);
  return Status::Ok();
}

Status ReadLlm(const YAML::Node& n, OpenAiConfig& c) {
  const std::string w = "llm";
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n, w,
                {"base_url", "model", "api_key", "temperature_perceive", "temperature_refine", "max_tokens",
                 "timeout_ms", "connect_timeout_ms", "max_attempts", "initial_backoff_ms", "max_backoff_ms",
                 "max_retry_after_ms", "repair_attempts", "image_detail", "response_format", "prompt_version",
                 "extra_headers"}));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "base_url", w, c.base_url));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "model", w, c.model));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "api_key", w, c.api_key));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "temperature_perceive", w, c.temperature_perceive));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "temperature_refine", w, c.temperature_refine));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_tokens", w, c.max_tokens));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "timeout_ms", w, c.timeout));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "connect_timeout_ms", w, c.connect_timeout));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_attempts", w, c.max_attempts));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "initial_backoff_ms", w, c.initial_backoff));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "max_backoff_ms", w, c.max_backoff));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "max_retry_after_ms", w, c.max_retry_after));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "repair_attempts", w, c.repair_attempts));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "image_detail", w, c.image_detail));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "response_format", w, c.response_format));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "prompt_version", w, c.prompt_version));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "extra_headers", w, c.extra_headers));
  return Status::Ok();
}

Status ReadEmbedder(const YAML::Node& n, EmbedderConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(n, "embedder", {"text", "image", "text_dim", "image_dim", "openai"}));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "text", "embedder", c.text));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "image", "embedder", c.image));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "text_dim", "embedder", c.text_dim));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "image_dim", "embedder", c.image_dim));
  if (const YAML::Node o = n["openai"]) {
    const std::string w = "embedder.openai";
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(o, w, {"base_url", "model", "api_key", "timeout_ms", "max_attempts"}));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "base_url", w, c.openai.base_url));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "model", w, c.openai.model));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "api_key", w, c.openai.api_key));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "timeout_ms", w, c.openai.timeout));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "max_attempts", w, c.openai.max_attempts));
  }
  return Status::Ok();
}

/// `local.rules`: the cue and rule switches by name (LocalRuleSwitches).
Status ReadLocalRules(const YAML::Node& n, local::LocalRules& rules) {
  const std::string w = "local.rules";
  std::set<std::string> names;
  for (const auto& sw : local::LocalRuleSwitches()) names.emplace(sw.name);
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(n, w, names));
  for (const auto& sw : local::LocalRuleSwitches()) {
    LOCOMEM_RETURN_IF_ERROR(Read(n, std::string(sw.name).c_str(), w, rules.*sw.field));
  }
  return Status::Ok();
}

Status ReadLocal(const YAML::Node& n, local::LocalBackendConfig& c) {
  const std::string w = "local";
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(n, w,
                                    {"command_weight",
                                     "vagueness_discount",
                                     "visual_weight",
                                     "stm_weight",
                                     "ltm_weight",
                                     "ltm_place_weight",
                                     "place_mass_half",
                                     "place_floor",
                                     "place_span",
                                     "place_kernel",
                                     "place_voters",
                                     "ltm_labelled_vote",
                                     "ltm_self_labelled_vote",
                                     "ltm_unlabelled_vote",
                                     "ltm_min_similarity",
                                     "ltm_text_floor",
                                     "ltm_image_floor",
                                     "temperature",
                                     "source_floor",
                                     "analysis_side",
                                     "use_visual",
                                     "rules",
                                     "command_phrases_file"}));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "command_weight", w, c.command_weight));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "visual_weight", w, c.visual_weight));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "stm_weight", w, c.stm_weight));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_weight", w, c.ltm_weight));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_place_weight", w, c.ltm_place_weight));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_labelled_vote", w, c.ltm_labelled_vote));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_self_labelled_vote", w, c.ltm_self_labelled_vote));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_unlabelled_vote", w, c.ltm_unlabelled_vote));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_mass_half", w, c.place_mass_half));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_floor", w, c.place_floor));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_span", w, c.place_span));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_kernel", w, c.place_kernel));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_voters", w, c.place_voters));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_min_similarity", w, c.ltm_min_similarity));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "vagueness_discount", w, c.vagueness_discount));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_text_floor", w, c.ltm_text_floor));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_image_floor", w, c.ltm_image_floor));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "temperature", w, c.temperature));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "source_floor", w, c.source_floor));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "analysis_side", w, c.analysis_side));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "use_visual", w, c.use_visual));
  if (const YAML::Node rules = n["rules"]) LOCOMEM_RETURN_IF_ERROR(ReadLocalRules(rules, c.rules));
  std::string phrases_file;
  LOCOMEM_RETURN_IF_ERROR(Read(n, "command_phrases_file", w, phrases_file));
  if (!phrases_file.empty()) {
    const std::string where = w + ".command_phrases_file '" + phrases_file + "'";
    std::ifstream in(phrases_file);
    if (!in) return InvalidArgument(where + ": cannot be read");
    c.command_phrases.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    LOCOMEM_RETURN_IF_ERROR(local::CheckCommandPhrases(c.command_phrases).WithContext(where));
  }
  return Status::Ok();
}

Status ReadFallback(const YAML::Node& n, FallbackConfig& c) {
  const std::string w = "fallback";
  LOCOMEM_RETURN_IF_ERROR(
      CheckKeys(n, w, {"enabled", "backend", "circuit_failures", "circuit_open_ms", "reserve_ms"}));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "enabled", w, c.enabled));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "backend", w, c.backend));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "circuit_failures", w, c.circuit_failures));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "circuit_open_ms", w, c.circuit_open));
  LOCOMEM_RETURN_IF_ERROR(ReadMs(n, "reserve_ms", w, c.reserve));
  return ValidateFallbackConfig(c);
}

Status ReadSpeech(const YAML::Node& n, speech::SpeechConfig& c) {
  const std::string w = "speech";
  LOCOMEM_RETURN_IF_ERROR(CheckKeys(n, w,
                                    {"recognizer", "max_audio_seconds", "min_audio_seconds", "max_audio_bytes",
                                     "silence_dbfs", "preload", "pocketsphinx", "openai", "fallback"}));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "recognizer", w, c.recognizer));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_audio_seconds", w, c.limits.max_seconds));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "min_audio_seconds", w, c.limits.min_seconds));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "max_audio_bytes", w, c.limits.max_bytes));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "silence_dbfs", w, c.limits.silence_dbfs));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "preload", w, c.preload));
  if (const YAML::Node p = n["pocketsphinx"]) {
    const std::string wp = "speech.pocketsphinx";
    speech::PocketSphinxConfig& ps = c.pocketsphinx;
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(p, wp,
                                      {"model_dir", "language_model", "open_vocabulary_words",
                                       "open_vocabulary_mass", "site_phrases_file", "site_dictionary_file",
                                       "decoders"}));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "model_dir", wp, ps.model_dir));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "language_model", wp, ps.language_model));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "open_vocabulary_words", wp, ps.open_vocabulary_words));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "open_vocabulary_mass", wp, ps.open_vocabulary_mass));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "site_phrases_file", wp, ps.site_phrases_file));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "site_dictionary_file", wp, ps.site_dictionary_file));
    LOCOMEM_RETURN_IF_ERROR(Read(p, "decoders", wp, ps.decoders));
  }
  if (const YAML::Node o = n["openai"]) {
    const std::string wo = "speech.openai";
    speech::TranscriptionConfig& t = c.openai;
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(o, wo,
                                      {"base_url", "model", "api_key", "language", "timeout_ms",
                                       "connect_timeout_ms", "max_attempts", "initial_backoff_ms",
                                       "max_backoff_ms", "max_retry_after_ms", "default_confidence"}));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "base_url", wo, t.base_url));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "model", wo, t.model));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "api_key", wo, t.api_key));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "language", wo, t.language));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "timeout_ms", wo, t.timeout));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "connect_timeout_ms", wo, t.connect_timeout));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "max_attempts", wo, t.max_attempts));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "initial_backoff_ms", wo, t.initial_backoff));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "max_backoff_ms", wo, t.max_backoff));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(o, "max_retry_after_ms", wo, t.max_retry_after));
    LOCOMEM_RETURN_IF_ERROR(Read(o, "default_confidence", wo, t.default_confidence));
  }
  if (const YAML::Node f = n["fallback"]) {
    const std::string wf = "speech.fallback";
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(f, wf, {"enabled", "circuit_failures", "circuit_open_ms", "reserve_ms"}));
    LOCOMEM_RETURN_IF_ERROR(Read(f, "enabled", wf, c.fallback.enabled));
    LOCOMEM_RETURN_IF_ERROR(Read(f, "circuit_failures", wf, c.fallback.circuit_failures));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(f, "circuit_open_ms", wf, c.fallback.circuit_open));
    LOCOMEM_RETURN_IF_ERROR(ReadMs(f, "reserve_ms", wf, c.fallback.reserve));
  }
  return speech::ValidateSpeechConfig(c);
}

Status ReadPipeline(const YAML::Node& n, AgentConfig& c) {
  PipelineConfig& p = c.pipeline;
  if (const YAML::Node v = n["condition"]) {
    const auto cond = ConditionFromName(v.as<std::string>());
    if (!cond)
      return InvalidArgument("condition: '" + v.as<std::string>() + "' is not nomem, stm or stm+ltm");
    p.condition = *cond;
  }
  LOCOMEM_RETURN_IF_ERROR(Read(n, "namespace", "", p.ns));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "backend", "", c.backend));
  LOCOMEM_RETURN_IF_ERROR(Read(n, "ltm_top_k", "", p.ltm_top_k));
  if (p.ltm_top_k < 1 || p.ltm_top_k > 100) return InvalidArgument("ltm_top_k must be in [1, 100]");
  LOCOMEM_RETURN_IF_ERROR(Read(n, "place_top_k", "", p.place_top_k));
  if (p.place_top_k < 0 || p.place_top_k > 100) return InvalidArgument("place_top_k must be in [0, 100]");
  if (const YAML::Node mc = n["memory_conflict"]) {
    const std::string w = "memory_conflict";
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(mc, w, {"min_events", "similarity"}));
    LOCOMEM_RETURN_IF_ERROR(Read(mc, "min_events", w, p.conflict_min_events));
    LOCOMEM_RETURN_IF_ERROR(Read(mc, "similarity", w, p.conflict_similarity));
    if (p.conflict_min_events < 0) return InvalidArgument("memory_conflict.min_events must be >= 0");
    if (!(p.conflict_similarity >= -1.0 && p.conflict_similarity <= 1.0))
      return InvalidArgument("memory_conflict.similarity must be in [-1, 1]");
  }
  if (const YAML::Node sl = n["self_label"]) {
    const std::string w = "self_label";
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(sl, w, {"max_vagueness", "max_discrepancy", "min_confidence"}));
    LOCOMEM_RETURN_IF_ERROR(Read(sl, "max_vagueness", w, p.self_label_max_vagueness));
    LOCOMEM_RETURN_IF_ERROR(Read(sl, "max_discrepancy", w, p.self_label_max_discrepancy));
    LOCOMEM_RETURN_IF_ERROR(Read(sl, "min_confidence", w, p.self_label_min_confidence));
    for (double v : {p.self_label_max_vagueness, p.self_label_max_discrepancy, p.self_label_min_confidence}) {
      if (!(v >= 0.0 && v <= 1.0)) return InvalidArgument("self_label: thresholds must be in [0, 1]");
    }
  }
  if (const YAML::Node g = n["guard"]) {
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(
        g, "guard",
        {"enabled", "policy_file", "window_seconds", "uncertain_previous_below", "clear_max_vagueness",
         "clear_max_discrepancy", "clear_min_confidence", "replacement_floor"}));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "enabled", "guard", p.guard_enabled));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "policy_file", "guard", c.guard_policy_file));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "window_seconds", "guard", p.guard_window_seconds));
    if (!(p.guard_window_seconds > 0.0) || !std::isfinite(p.guard_window_seconds))
      return InvalidArgument("guard.window_seconds must be a positive number of seconds");
    GuardThresholds& t = c.guard_thresholds;
    LOCOMEM_RETURN_IF_ERROR(Read(g, "uncertain_previous_below", "guard", t.uncertain_previous_below));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "clear_max_vagueness", "guard", t.clear_max_vagueness));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "clear_max_discrepancy", "guard", t.clear_max_discrepancy));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "clear_min_confidence", "guard", t.clear_min_confidence));
    LOCOMEM_RETURN_IF_ERROR(Read(g, "replacement_floor", "guard", t.replacement_floor));
    LOCOMEM_RETURN_IF_ERROR(ValidateGuardThresholds(t).WithContext("guard"));
  }
  if (const YAML::Node cl = n["clarity"]) {
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(cl, "clarity", {"w_vagueness", "w_discrepancy", "w_confidence"}));
    LOCOMEM_RETURN_IF_ERROR(Read(cl, "w_vagueness", "clarity", p.clarity_w_vagueness));
    LOCOMEM_RETURN_IF_ERROR(Read(cl, "w_discrepancy", "clarity", p.clarity_w_discrepancy));
    LOCOMEM_RETURN_IF_ERROR(Read(cl, "w_confidence", "clarity", p.clarity_w_confidence));
  }
  if (const YAML::Node t = n["threshold"]) {
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(t, "threshold", {"base", "step", "max"}));
    LOCOMEM_RETURN_IF_ERROR(Read(t, "base", "threshold", p.threshold_base));
    LOCOMEM_RETURN_IF_ERROR(Read(t, "step", "threshold", p.threshold_step));
    LOCOMEM_RETURN_IF_ERROR(Read(t, "max", "threshold", p.threshold_max));
  }
  return Status::Ok();
}

}  // namespace

Result<AgentConfig> AgentConfigFromYaml(const YAML::Node& node) {
  AgentConfig c;
  if (!node || node.IsNull()) return c;
  try {
    LOCOMEM_RETURN_IF_ERROR(CheckKeys(
        node, "",
        {"condition", "namespace", "backend", "guard", "clarity", "threshold", "ltm_top_k", "place_top_k",
         "self_label", "memory_conflict", "llm", "embedder", "local", "cascade", "fallback", "speech"}));
    LOCOMEM_RETURN_IF_ERROR(ReadPipeline(node, c));
    if (const YAML::Node l = node["llm"]) LOCOMEM_RETURN_IF_ERROR(ReadLlm(l, c.llm));
    if (const YAML::Node e = node["embedder"]) LOCOMEM_RETURN_IF_ERROR(ReadEmbedder(e, c.embedder));
    if (const YAML::Node l = node["local"]) LOCOMEM_RETURN_IF_ERROR(ReadLocal(l, c.local));
    if (const YAML::Node k = node["cascade"])
      LOCOMEM_RETURN_IF_ERROR(cascade::ReadCascadeConfig(k, c.cascade));
    if (const YAML::Node f = node["fallback"]) LOCOMEM_RETURN_IF_ERROR(ReadFallback(f, c.fallback));
    if (const YAML::Node s = node["speech"]) LOCOMEM_RETURN_IF_ERROR(ReadSpeech(s, c.speech));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string("agent config: ") + e.what());
  }
  if (c.backend != "local" && c.backend != "openai" && c.backend != "cascade") {
    return InvalidArgument("backend: '" + c.backend + "' is not local or openai or cascade");
  }
  return c;
}

Result<AgentConfig> ParseAgentConfig(std::string_view yaml) {
  try {
    return AgentConfigFromYaml(YAML::Load(std::string(yaml)));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string("agent config is not valid YAML: ") + e.what());
  }
}

void ApplyEnvOverrides(AgentConfig& cfg) {
  if (const char* b = std::getenv("LOCOMEM_BACKEND"); b && *b) cfg.backend = b;
  ApplyEnvOverrides(cfg.llm);
  ApplyEnvOverrides(cfg.embedder.openai);
  speech::ApplyEnvOverrides(cfg.speech.openai);
}

}  // namespace locomem::agent
