// YAML loading of AgentConfig (construction: agent_factory.cc).
#include "locomem/agent/agent_config.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <utility>
#include <vector>

namespace locomem::agent {
namespace {

using config::Section;

Status ReadLlm(const Section& s, OpenAiConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"base_url", "model", "api_key", "temperature_perceive", "temperature_refine", "max_tokens",
                   "timeout_ms", "connect_timeout_ms", "max_attempts", "initial_backoff_ms", "max_backoff_ms",
                   "max_retry_after_ms", "repair_attempts", "image_detail", "response_format",
                   "prompt_version", "extra_headers"}));
  LOCOMEM_RETURN_IF_ERROR(s.String("base_url", &c.base_url));
  LOCOMEM_RETURN_IF_ERROR(s.String("model", &c.model));
  LOCOMEM_RETURN_IF_ERROR(s.Secret("api_key", &c.api_key));
  LOCOMEM_RETURN_IF_ERROR(s.Double("temperature_perceive", &c.temperature_perceive));
  LOCOMEM_RETURN_IF_ERROR(s.Double("temperature_refine", &c.temperature_refine));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_tokens", &c.max_tokens));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("timeout_ms", &c.timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("connect_timeout_ms", &c.connect_timeout));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_attempts", &c.max_attempts));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("initial_backoff_ms", &c.initial_backoff));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("max_backoff_ms", &c.max_backoff));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("max_retry_after_ms", &c.max_retry_after));
  LOCOMEM_RETURN_IF_ERROR(s.Int("repair_attempts", &c.repair_attempts));
  LOCOMEM_RETURN_IF_ERROR(s.String("image_detail", &c.image_detail));
  LOCOMEM_RETURN_IF_ERROR(s.String("response_format", &c.response_format));
  LOCOMEM_RETURN_IF_ERROR(s.String("prompt_version", &c.prompt_version));
  // Headers may carry credentials ("Authorization: ..."): never printed.
  LOCOMEM_RETURN_IF_ERROR(s.StringList("extra_headers", &c.extra_headers));
  // A list either way, so the printed configuration reads back.
  s.Bind("extra_headers", [&c] {
    YAML::Node list(YAML::NodeType::Sequence);
    for (std::size_t i = 0; i < c.extra_headers.size(); ++i) list.push_back("<redacted>");
    return list;
  });
  return Status::Ok();
}

Status ReadEmbedder(const Section& s, EmbedderConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"text", "image", "text_dim", "image_dim", "openai"}));
  LOCOMEM_RETURN_IF_ERROR(s.String("text", &c.text));
  LOCOMEM_RETURN_IF_ERROR(s.String("image", &c.image));
  LOCOMEM_RETURN_IF_ERROR(s.Int("text_dim", &c.text_dim));
  LOCOMEM_RETURN_IF_ERROR(s.Int("image_dim", &c.image_dim));
  const Section o = s.Child("openai");
  LOCOMEM_RETURN_IF_ERROR(o.CheckKeys({"base_url", "model", "api_key", "timeout_ms", "max_attempts"}));
  LOCOMEM_RETURN_IF_ERROR(o.String("base_url", &c.openai.base_url));
  LOCOMEM_RETURN_IF_ERROR(o.String("model", &c.openai.model));
  LOCOMEM_RETURN_IF_ERROR(o.Secret("api_key", &c.openai.api_key));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("timeout_ms", &c.openai.timeout));
  return o.Int("max_attempts", &c.openai.max_attempts);
}

/// `local.rules`: the cue and rule switches by name (LocalRuleSwitches).
Status ReadLocalRules(const Section& s, local::LocalRules& rules) {
  std::vector<std::string> names;
  for (const auto& sw : local::LocalRuleSwitches()) names.emplace_back(sw.name);
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys(names));
  for (const auto& sw : local::LocalRuleSwitches())
    LOCOMEM_RETURN_IF_ERROR(s.Bool(sw.name, &(rules.*sw.field)));
  return Status::Ok();
}

Status ReadLocal(const Section& s, local::LocalBackendConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"place_floor", "place_span", "place_kernel", "place_voters", "ltm_labelled_vote",
                   "ltm_self_labelled_vote", "ltm_unlabelled_vote", "ltm_min_similarity", "ltm_text_floor",
                   "ltm_image_floor", "analysis_side", "use_visual", "rules", "command_phrases_file",
                   "fusion_model_file"}));
  for (auto [key, field] : std::initializer_list<std::pair<const char*, double*>>{
           {"ltm_labelled_vote", &c.ltm_labelled_vote},
           {"ltm_self_labelled_vote", &c.ltm_self_labelled_vote},
           {"ltm_unlabelled_vote", &c.ltm_unlabelled_vote},
           {"place_floor", &c.place_floor},
           {"place_span", &c.place_span},
           {"place_kernel", &c.place_kernel},
           {"ltm_min_similarity", &c.ltm_min_similarity},
           {"ltm_text_floor", &c.ltm_text_floor},
           {"ltm_image_floor", &c.ltm_image_floor}}) {
    LOCOMEM_RETURN_IF_ERROR(s.Double(key, field));
  }
  LOCOMEM_RETURN_IF_ERROR(s.Int("place_voters", &c.place_voters));
  LOCOMEM_RETURN_IF_ERROR(s.Int("analysis_side", &c.analysis_side));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("use_visual", &c.use_visual));
  LOCOMEM_RETURN_IF_ERROR(ReadLocalRules(s.Child("rules"), c.rules));
  std::string phrases_file;
  LOCOMEM_RETURN_IF_ERROR(s.String("command_phrases_file", &phrases_file));
  // The file name is not kept in the struct (its text is): print it by value.
  s.Bind("command_phrases_file", [phrases_file] { return YAML::Node(phrases_file); });
  if (!phrases_file.empty()) {
    const std::string where = s.KeyPath("command_phrases_file") + " '" + phrases_file + "'";
    std::ifstream in(phrases_file);
    if (!in) return InvalidArgument(where + ": cannot be read");
    c.command_phrases.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    LOCOMEM_RETURN_IF_ERROR(local::CheckCommandPhrases(c.command_phrases).WithContext(where));
  }
  std::string model_file;
  LOCOMEM_RETURN_IF_ERROR(s.String("fusion_model_file", &model_file));
  s.Bind("fusion_model_file", [model_file] { return YAML::Node(model_file); });
  if (!model_file.empty()) {
    const std::string where = s.KeyPath("fusion_model_file") + " '" + model_file + "'";
    std::ifstream in(model_file);
    if (!in) return InvalidArgument(where + ": cannot be read");
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    auto model = local::FusionModel::FromJson(text);
    if (!model.ok()) return model.status().WithContext(where);
    if (model->id.empty()) model->id = "file:" + model_file;
    c.fusion_model = std::make_shared<const local::FusionModel>(std::move(model).value());
  }
  return Status::Ok();
}

Status ReadFallback(const Section& s, FallbackConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"enabled", "backend", "circuit_failures", "circuit_open_ms", "reserve_ms"}));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("enabled", &c.enabled));
  // The only fallback there is: the offline backend.
  LOCOMEM_RETURN_IF_ERROR(s.Enum("backend", &c.backend, {{"local", BackendKind::kLocal}}));
  LOCOMEM_RETURN_IF_ERROR(s.Int("circuit_failures", &c.circuit_failures));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("circuit_open_ms", &c.circuit_open));
  LOCOMEM_RETURN_IF_ERROR(s.Millis("reserve_ms", &c.reserve));
  return s.present() ? ValidateFallbackConfig(c) : Status::Ok();
}

Status ReadSpeech(const Section& s, speech::SpeechConfig& c) {
  LOCOMEM_RETURN_IF_ERROR(
      s.CheckKeys({"recognizer", "max_audio_seconds", "min_audio_seconds", "max_audio_bytes", "silence_dbfs",
                   "preload", "pocketsphinx", "openai", "fallback"}));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("recognizer", &c.recognizer, speech::RecognizerKindNames()));
  LOCOMEM_RETURN_IF_ERROR(s.Double("max_audio_seconds", &c.limits.max_seconds));
  LOCOMEM_RETURN_IF_ERROR(s.Double("min_audio_seconds", &c.limits.min_seconds));
  LOCOMEM_RETURN_IF_ERROR(s.Int("max_audio_bytes", &c.limits.max_bytes));
  LOCOMEM_RETURN_IF_ERROR(s.Double("silence_dbfs", &c.limits.silence_dbfs));
  LOCOMEM_RETURN_IF_ERROR(s.Bool("preload", &c.preload));
  const Section p = s.Child("pocketsphinx");
  speech::PocketSphinxConfig& ps = c.pocketsphinx;
  LOCOMEM_RETURN_IF_ERROR(p.CheckKeys(
      {"model_dir", "language_model", "open_vocabulary_words", "open_vocabulary_mass", "site_phrases_file",
       "site_dictionary_file", "decoders", "decoder_options", "noise_suppression", "noise_prime_ms"}));
  LOCOMEM_RETURN_IF_ERROR(p.String("model_dir", &ps.model_dir));
  LOCOMEM_RETURN_IF_ERROR(p.String("language_model", &ps.language_model));
  LOCOMEM_RETURN_IF_ERROR(p.Int("open_vocabulary_words", &ps.open_vocabulary_words));
  LOCOMEM_RETURN_IF_ERROR(p.Double("open_vocabulary_mass", &ps.open_vocabulary_mass));
  LOCOMEM_RETURN_IF_ERROR(p.String("site_phrases_file", &ps.site_phrases_file));
  LOCOMEM_RETURN_IF_ERROR(p.String("site_dictionary_file", &ps.site_dictionary_file));
  LOCOMEM_RETURN_IF_ERROR(p.Int("decoders", &ps.decoders));
  LOCOMEM_RETURN_IF_ERROR(p.String("decoder_options", &ps.decoder_options));
  LOCOMEM_RETURN_IF_ERROR(p.Enum<std::string>("noise_suppression", &ps.noise_suppression,
                                              {{"off", "off"},
                                               {"low", "low"},
                                               {"moderate", "moderate"},
                                               {"high", "high"},
                                               {"very_high", "very_high"}}));
  LOCOMEM_RETURN_IF_ERROR(p.Int("noise_prime_ms", &ps.noise_prime_ms, 0, 500));
  const Section o = s.Child("openai");
  speech::TranscriptionConfig& t = c.openai;
  LOCOMEM_RETURN_IF_ERROR(o.CheckKeys({"base_url", "model", "api_key", "language", "timeout_ms",
                                       "connect_timeout_ms", "max_attempts", "initial_backoff_ms",
                                       "max_backoff_ms", "max_retry_after_ms", "default_confidence"}));
  LOCOMEM_RETURN_IF_ERROR(o.String("base_url", &t.base_url));
  LOCOMEM_RETURN_IF_ERROR(o.String("model", &t.model));
  LOCOMEM_RETURN_IF_ERROR(o.Secret("api_key", &t.api_key));
  LOCOMEM_RETURN_IF_ERROR(o.String("language", &t.language));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("timeout_ms", &t.timeout));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("connect_timeout_ms", &t.connect_timeout));
  LOCOMEM_RETURN_IF_ERROR(o.Int("max_attempts", &t.max_attempts));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("initial_backoff_ms", &t.initial_backoff));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("max_backoff_ms", &t.max_backoff));
  LOCOMEM_RETURN_IF_ERROR(o.Millis("max_retry_after_ms", &t.max_retry_after));
  LOCOMEM_RETURN_IF_ERROR(o.Double("default_confidence", &t.default_confidence));
  const Section f = s.Child("fallback");
  LOCOMEM_RETURN_IF_ERROR(f.CheckKeys({"enabled", "circuit_failures", "circuit_open_ms", "reserve_ms"}));
  LOCOMEM_RETURN_IF_ERROR(f.Bool("enabled", &c.fallback.enabled));
  LOCOMEM_RETURN_IF_ERROR(f.Int("circuit_failures", &c.fallback.circuit_failures));
  LOCOMEM_RETURN_IF_ERROR(f.Millis("circuit_open_ms", &c.fallback.circuit_open));
  LOCOMEM_RETURN_IF_ERROR(f.Millis("reserve_ms", &c.fallback.reserve));
  return s.present() ? speech::ValidateSpeechConfig(c) : Status::Ok();
}

// Read through the one name table (locomem/condition.h), not Section::Enum,
// so that a config accepts exactly the spellings a REST body or the CLI does.
Status ReadCondition(const Section& s, PipelineConfig& p) {
  std::string text(ConditionName(p.condition));
  LOCOMEM_RETURN_IF_ERROR(s.String("condition", &text));
  Condition* out = &p.condition;
  s.Bind("condition", [out] { return YAML::Node(std::string(ConditionName(*out))); });
  const auto c = ConditionFromName(text);
  if (!c) return s.Invalid("condition", "one of " + AcceptedConditionNames(), text);
  p.condition = *c;
  return Status::Ok();
}

Status ReadGuard(const Section& g, AgentConfig& c) {
  PipelineConfig& p = c.pipeline;
  LOCOMEM_RETURN_IF_ERROR(g.CheckKeys({"enabled", "policy_file", "window_seconds", "uncertain_previous_below",
                                       "clear_max_vagueness", "clear_max_discrepancy", "clear_min_confidence",
                                       "replacement_floor"}));
  LOCOMEM_RETURN_IF_ERROR(g.Bool("enabled", &p.guard_enabled));
  LOCOMEM_RETURN_IF_ERROR(g.String("policy_file", &c.guard_policy_file));
  LOCOMEM_RETURN_IF_ERROR(g.Double("window_seconds", &p.guard_window_seconds));
  if (!(p.guard_window_seconds > 0.0) || !std::isfinite(p.guard_window_seconds))
    return g.Invalid("window_seconds", "a positive number of seconds",
                     std::to_string(p.guard_window_seconds));
  GuardThresholds& t = c.guard_thresholds;
  LOCOMEM_RETURN_IF_ERROR(g.Double("uncertain_previous_below", &t.uncertain_previous_below));
  LOCOMEM_RETURN_IF_ERROR(g.Double("clear_max_vagueness", &t.clear_max_vagueness));
  LOCOMEM_RETURN_IF_ERROR(g.Double("clear_max_discrepancy", &t.clear_max_discrepancy));
  LOCOMEM_RETURN_IF_ERROR(g.Double("clear_min_confidence", &t.clear_min_confidence));
  LOCOMEM_RETURN_IF_ERROR(g.Double("replacement_floor", &t.replacement_floor));
  return g.present() ? ValidateGuardThresholds(t).WithContext(g.path()) : Status::Ok();
}

Status ReadPipeline(const Section& s, AgentConfig& c) {
  PipelineConfig& p = c.pipeline;
  LOCOMEM_RETURN_IF_ERROR(ReadCondition(s, p));
  LOCOMEM_RETURN_IF_ERROR(s.String("namespace", &p.ns));
  LOCOMEM_RETURN_IF_ERROR(s.Enum("backend", &c.backend, BackendKindNames()));
  LOCOMEM_RETURN_IF_ERROR(s.Int("ltm_top_k", &p.ltm_top_k, 1, 100));
  LOCOMEM_RETURN_IF_ERROR(s.Int("place_top_k", &p.place_top_k, 0, 100));
  const Section mc = s.Child("memory_conflict");
  LOCOMEM_RETURN_IF_ERROR(mc.CheckKeys({"min_events", "similarity"}));
  LOCOMEM_RETURN_IF_ERROR(mc.Int("min_events", &p.conflict_min_events, 0));
  LOCOMEM_RETURN_IF_ERROR(mc.Double("similarity", &p.conflict_similarity, -1.0, 1.0));
  const Section sl = s.Child("self_label");
  LOCOMEM_RETURN_IF_ERROR(sl.CheckKeys({"max_vagueness", "max_discrepancy", "min_confidence"}));
  LOCOMEM_RETURN_IF_ERROR(sl.Double("max_vagueness", &p.self_label_max_vagueness, 0.0, 1.0));
  LOCOMEM_RETURN_IF_ERROR(sl.Double("max_discrepancy", &p.self_label_max_discrepancy, 0.0, 1.0));
  LOCOMEM_RETURN_IF_ERROR(sl.Double("min_confidence", &p.self_label_min_confidence, 0.0, 1.0));
  LOCOMEM_RETURN_IF_ERROR(ReadGuard(s.Child("guard"), c));
  const Section cl = s.Child("clarity");
  LOCOMEM_RETURN_IF_ERROR(cl.CheckKeys({"w_vagueness", "w_discrepancy", "w_confidence"}));
  LOCOMEM_RETURN_IF_ERROR(cl.Double("w_vagueness", &p.clarity_w_vagueness));
  LOCOMEM_RETURN_IF_ERROR(cl.Double("w_discrepancy", &p.clarity_w_discrepancy));
  LOCOMEM_RETURN_IF_ERROR(cl.Double("w_confidence", &p.clarity_w_confidence));
  const Section t = s.Child("threshold");
  LOCOMEM_RETURN_IF_ERROR(t.CheckKeys({"base", "step", "max"}));
  LOCOMEM_RETURN_IF_ERROR(t.Double("base", &p.threshold_base));
  LOCOMEM_RETURN_IF_ERROR(t.Double("step", &p.threshold_step));
  return t.Double("max", &p.threshold_max);
}

}  // namespace

Status ParseAgentSection(const config::Section& s, AgentConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"condition", "namespace", "backend", "guard", "clarity", "threshold",
                                       "ltm_top_k", "place_top_k", "self_label", "memory_conflict", "llm",
                                       "embedder", "local", "cascade", "fallback", "speech"}));
  LOCOMEM_RETURN_IF_ERROR(ReadPipeline(s, *c));
  LOCOMEM_RETURN_IF_ERROR(ReadLlm(s.Child("llm"), c->llm));
  LOCOMEM_RETURN_IF_ERROR(ReadEmbedder(s.Child("embedder"), c->embedder));
  LOCOMEM_RETURN_IF_ERROR(ReadLocal(s.Child("local"), c->local));
  LOCOMEM_RETURN_IF_ERROR(cascade::ParseCascadeSection(s.Child("cascade"), c->cascade));
  LOCOMEM_RETURN_IF_ERROR(ReadFallback(s.Child("fallback"), c->fallback));
  return ReadSpeech(s.Child("speech"), c->speech);
}

Result<AgentConfig> AgentConfigFromYaml(const YAML::Node& node) {
  AgentConfig c;
  LOCOMEM_RETURN_IF_ERROR(ParseAgentSection(config::Section::Root(node), &c));
  return c;
}

Result<AgentConfig> ParseAgentConfig(std::string_view yaml) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::ParseYaml(std::string(yaml), ""));
  return AgentConfigFromYaml(root);
}

Status ApplyEnvOverrides(AgentConfig& cfg, const config::Environment& env) {
  LOCOMEM_RETURN_IF_ERROR(env.OverrideEnum("LOCOMEM_BACKEND", &cfg.backend, BackendKindNames()));
  // One OpenAI-compatible key serves every client that has none of its own.
  const std::string shared_key = env.NonEmpty("OPENAI_API_KEY");
  const auto key = [&](std::string_view own, std::string* out) {
    if (auto v = env.NonEmpty(own); !v.empty()) {
      *out = std::move(v);
    } else if (!shared_key.empty() && out->empty()) {
      *out = shared_key;
    }
  };
  (void)env.Override("LOCOMEM_LLM_BASE_URL", &cfg.llm.base_url);
  (void)env.Override("LOCOMEM_LLM_MODEL", &cfg.llm.model);
  key("LOCOMEM_LLM_API_KEY", &cfg.llm.api_key);
  OpenAiEmbedderConfig& e = cfg.embedder.openai;
  if (auto v = env.NonEmpty("LOCOMEM_EMBED_BASE_URL"); !v.empty()) {
    e.base_url = std::move(v);
  } else {
    (void)env.Override("LOCOMEM_LLM_BASE_URL", &e.base_url);
  }
  (void)env.Override("LOCOMEM_EMBED_MODEL", &e.model);
  key("LOCOMEM_LLM_API_KEY", &e.api_key);
  speech::TranscriptionConfig& t = cfg.speech.openai;
  (void)env.Override("LOCOMEM_ASR_BASE_URL", &t.base_url);
  (void)env.Override("LOCOMEM_ASR_MODEL", &t.model);
  key("LOCOMEM_ASR_API_KEY", &t.api_key);
  return Status::Ok();
}

}  // namespace locomem::agent
