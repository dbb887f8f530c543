// AgentConfig YAML loading (unknown keys rejected), env overrides, factories.
#include "locomem/agent/agent_config.h"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>

#include "locomem/agent/agent_factory.h"

namespace locomem::agent {
namespace {

TEST(AgentConfigTest, DefaultsEqualTheMethodTable) {
  auto c = ParseAgentConfig("");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->pipeline.condition, Condition::kStmLtm);
  EXPECT_DOUBLE_EQ(c->pipeline.clarity_w_vagueness, 0.3);
  EXPECT_DOUBLE_EQ(c->pipeline.clarity_w_discrepancy, 0.5);
  EXPECT_DOUBLE_EQ(c->pipeline.clarity_w_confidence, 0.2);
  EXPECT_DOUBLE_EQ(c->pipeline.threshold_base, 0.35);
  EXPECT_DOUBLE_EQ(c->pipeline.threshold_step, 0.01);
  EXPECT_DOUBLE_EQ(c->pipeline.threshold_max, 0.75);
  EXPECT_EQ(c->pipeline.ltm_top_k, 5);
  EXPECT_EQ(c->llm.model, "gpt-4o");
  EXPECT_EQ(c->llm.max_tokens, 600);
  EXPECT_DOUBLE_EQ(c->llm.temperature_perceive, 0.7);
  EXPECT_DOUBLE_EQ(c->llm.temperature_refine, 0.5);
  EXPECT_EQ(c->embedder.text_dim, 768);
  EXPECT_EQ(c->embedder.image_dim, 768);
  EXPECT_EQ(c->backend, BackendKind::kLocal);
}

// The config's `condition:` is read by the one name table (locomem/condition.h),
// as REST bodies and the CLI are: every spelling, in any case.
TEST(AgentConfigTest, ConditionTakesEverySpellingOfTheOneTable) {
  for (const ConditionSpelling& sp : kConditionSpellings) {
    std::string upper(sp.name);
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    for (const std::string& given : {std::string(sp.name), upper}) {
      auto c = ParseAgentConfig("condition: \"" + given + "\"\n");
      ASSERT_TRUE(c.ok()) << given << ": " << c.status().ToString();
      EXPECT_EQ(c->pipeline.condition, sp.value) << given;
    }
  }
  for (const char* bad : {"none", "full", "stm-ltm"}) {
    auto c = ParseAgentConfig(std::string("condition: ") + bad + "\n");
    ASSERT_FALSE(c.ok()) << bad;
    EXPECT_EQ(c.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(c.status().message().find(AcceptedConditionNames()), std::string::npos) << c.status().message();
  }
}

TEST(AgentConfigTest, ParsesEverySection) {
  auto c = ParseAgentConfig(R"(
condition: stm
namespace: site-7
backend: openai
guard: {enabled: false}
clarity: {w_vagueness: 0.25, w_discrepancy: 0.5, w_confidence: 0.25}
threshold: {base: 0.4, step: 0.02, max: 0.8}
ltm_top_k: 7
llm:
  base_url: http://127.0.0.1:8000/v1
  model: llama3
  temperature_perceive: 0.1
  max_tokens: 300
  timeout_ms: 1500
  max_attempts: 2
  response_format: json_object
embedder: {text: hashed, text_dim: 256, image_dim: 128}
local: {place_voters: 7, use_visual: false}
)");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->pipeline.condition, Condition::kStmOnly);
  EXPECT_EQ(c->pipeline.ns, "site-7");
  EXPECT_EQ(c->backend, BackendKind::kOpenAi);
  EXPECT_FALSE(c->pipeline.guard_enabled);
  EXPECT_DOUBLE_EQ(c->pipeline.clarity_w_confidence, 0.25);
  EXPECT_DOUBLE_EQ(c->pipeline.threshold_max, 0.8);
  EXPECT_EQ(c->pipeline.ltm_top_k, 7);
  EXPECT_EQ(c->llm.model, "llama3");
  EXPECT_EQ(c->llm.timeout.count(), 1500);
  EXPECT_EQ(c->llm.max_attempts, 2);
  EXPECT_EQ(c->llm.response_format, "json_object");
  EXPECT_EQ(c->embedder.text_dim, 256);
  EXPECT_EQ(c->local.place_voters, 7);
  EXPECT_FALSE(c->local.use_visual);
}

TEST(AgentConfigTest, LocalRuleSwitchesAreReadByName) {
  auto c = ParseAgentConfig("local: {rules: {path_obstacle: false, negation: false}}");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_FALSE(c->local.rules.path_obstacle);
  EXPECT_FALSE(c->local.rules.negation);
  EXPECT_TRUE(c->local.rules.after_ladder_up);
  EXPECT_EQ(ParseAgentConfig("local: {rules: {no_such_cue: false}}")
                .status()
                .message()
                .rfind("config: unknown key 'local.rules.no_such_cue' (known: ", 0),
            0u);
  EXPECT_EQ(ParseAgentConfig("local: {rules: {negation: maybe}}")
                .status()
                .message()
                .rfind("config: 'local.rules.negation' must be true or false, got 'maybe' at line 1:", 0),
            0u);
}

TEST(AgentConfigTest, RejectsUnknownKeysAndBadValues) {
  EXPECT_EQ(ParseAgentConfig("condtion: stm")
                .status()
                .message()
                .rfind("config: unknown key 'condtion' (known: ", 0),
            0u);
  EXPECT_EQ(ParseAgentConfig("llm: {modle: x}")
                .status()
                .message()
                .rfind("config: unknown key 'llm.modle' (known: ", 0),
            0u);
  EXPECT_NE(
      ParseAgentConfig("condition: everything")
          .status()
          .message()
          .find("config: 'condition' must be one of " + AcceptedConditionNames() + ", got 'everything'"),
      std::string::npos);
  EXPECT_EQ(ParseAgentConfig("backend: magic").status().message(),
            "config: 'backend' must be one of local, openai, or cascade, got 'magic' at line 1:10");
  EXPECT_EQ(ParseAgentConfig("llm: {max_tokens: many}")
                .status()
                .message()
                .rfind("config: 'llm.max_tokens' must be an integer, got 'many' at line 1:", 0),
            0u);
  EXPECT_FALSE(ParseAgentConfig("ltm_top_k: 0").ok());
  EXPECT_FALSE(ParseAgentConfig("[1, 2").ok());
  EXPECT_FALSE(ParseAgentConfig("guard: {enabled: true, table: x}").ok());
  // Speech front end: named where it is read.
  EXPECT_NE(
      ParseAgentConfig("speech: {pocketsphinx: {noise_suppression: loud}}")
          .status()
          .message()
          .find("config: 'speech.pocketsphinx.noise_suppression' must be one of off, low, moderate, high, or "
                "very_high, got 'loud'"),
      std::string::npos)
      << ParseAgentConfig("speech: {pocketsphinx: {noise_suppression: loud}}").status().message();
  EXPECT_NE(ParseAgentConfig("speech: {pocketsphinx: {noise_prime_ms: 900}}")
                .status()
                .message()
                .find("speech.pocketsphinx.noise_prime_ms"),
            std::string::npos);
  auto ns = ParseAgentConfig("speech: {pocketsphinx: {noise_suppression: very_high, noise_prime_ms: 0}}");
  ASSERT_TRUE(ns.ok()) << ns.status().ToString();
  EXPECT_EQ(ns->speech.pocketsphinx.noise_suppression, "very_high");
  EXPECT_EQ(ns->speech.pocketsphinx.noise_prime_ms, 0);
  // The recogniser is a typed kind with the one message format.
  for (const auto kind : {speech::RecognizerKind::kPocketSphinx, speech::RecognizerKind::kOpenAi,
                          speech::RecognizerKind::kNone}) {
    auto parsed =
        ParseAgentConfig("speech: {recognizer: " + std::string(speech::RecognizerKindName(kind)) + "}");
    ASSERT_TRUE(parsed.ok()) << parsed.status().ToString();
    EXPECT_EQ(parsed->speech.recognizer, kind);
  }
  EXPECT_EQ(ParseAgentConfig("").value().speech.recognizer, speech::RecognizerKind::kPocketSphinx);
  EXPECT_NE(
      ParseAgentConfig("speech: {recognizer: whisper}")
          .status()
          .message()
          .find("config: 'speech.recognizer' must be one of pocketsphinx, openai, or none, got 'whisper'"),
      std::string::npos)
      << ParseAgentConfig("speech: {recognizer: whisper}").status().message();
}

TEST(AgentConfigTest, GuardWindowAndThresholdsAreSettable) {
  auto d = ParseAgentConfig("");
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d->pipeline.guard_window_seconds, 45.0);  // the STM window
  EXPECT_DOUBLE_EQ(d->guard_thresholds.replacement_floor, 0.15);
  EXPECT_DOUBLE_EQ(d->guard_thresholds.uncertain_previous_below, 0.5);
  auto c = ParseAgentConfig(R"(
guard:
  window_seconds: 30
  uncertain_previous_below: 0.4
  clear_max_vagueness: 0.2
  clear_max_discrepancy: 0.3
  clear_min_confidence: 0.9
  replacement_floor: 0.1
)");
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_DOUBLE_EQ(c->pipeline.guard_window_seconds, 30.0);
  EXPECT_DOUBLE_EQ(c->guard_thresholds.uncertain_previous_below, 0.4);
  EXPECT_DOUBLE_EQ(c->guard_thresholds.clear_max_vagueness, 0.2);
  EXPECT_DOUBLE_EQ(c->guard_thresholds.clear_max_discrepancy, 0.3);
  EXPECT_DOUBLE_EQ(c->guard_thresholds.clear_min_confidence, 0.9);
  EXPECT_DOUBLE_EQ(c->guard_thresholds.replacement_floor, 0.1);
  auto g = MakeSafetyGuard(*c);
  ASSERT_TRUE(g.ok());
  EXPECT_DOUBLE_EQ(g->thresholds().replacement_floor, 0.1);

  EXPECT_EQ(ParseAgentConfig("guard: {floor: 0.1}")
                .status()
                .message()
                .rfind("config: unknown key 'guard.floor' (known: ", 0),
            0u);
  EXPECT_NE(ParseAgentConfig("guard: {window_seconds: 0}").status().message().find("window_seconds"),
            std::string::npos);
  EXPECT_NE(ParseAgentConfig("guard: {replacement_floor: 2}").status().message().find("replacement_floor"),
            std::string::npos);
  EXPECT_FALSE(ParseAgentConfig("guard: {replacement_floor: 0.6}").ok());  // above uncertain_previous_below
}

/// `text` read as the `agent:` mapping of the file `prediction.yaml`.
Status ParseAgentFile(const std::string& text) {
  auto root = config::ParseYaml(text, "prediction.yaml");
  if (!root.ok()) return root.status();
  AgentConfig cfg;
  return ParseAgentSection(config::Section::Root(*root, "prediction.yaml").Child("agent"), &cfg);
}

TEST(AgentConfigTest, KindsAreReadOnceFromTheirOneTable) {
  for (const auto& [name, kind] : BackendKindNames()) {
    auto c = ParseAgentConfig("backend: " + name);
    ASSERT_TRUE(c.ok()) << name << ": " << c.status().ToString();
    EXPECT_EQ(c->backend, kind);
    EXPECT_EQ(BackendKindName(kind), name);
    EXPECT_EQ(BackendKindFromName(name), kind);
  }
  EXPECT_EQ(BackendKindFromName("Local"), std::nullopt);
  for (const auto& [name, kind] : speech::RecognizerKindNames()) {
    auto c = ParseAgentConfig("speech: {recognizer: " + name + "}");
    ASSERT_TRUE(c.ok()) << name << ": " << c.status().ToString();
    EXPECT_EQ(c->speech.recognizer, kind);
  }
}

TEST(AgentConfigTest, BadKindSpellingsNameTheFileAndLine) {
  EXPECT_EQ(
      ParseAgentFile("agent:\n  backend: gpt\n").message(),
      "config: 'agent.backend' must be one of local, openai, or cascade, got 'gpt' at prediction.yaml:2:12");
  EXPECT_EQ(ParseAgentFile("agent:\n  fallback: {backend: openai}\n").message(),
            "config: 'agent.fallback.backend' must be one of local, got 'openai' at prediction.yaml:2:23");
  EXPECT_EQ(
      ParseAgentFile("agent:\n  speech:\n    recognizer: whisper\n").message(),
      "config: 'agent.speech.recognizer' must be one of pocketsphinx, openai, or none, got 'whisper' at "
      "prediction.yaml:3:17");
  // Outside a file: the variable or the flag is named instead.
  AgentConfig c;
  EXPECT_EQ(
      ApplyEnvOverrides(c, config::Environment({{"LOCOMEM_BACKEND", "gpu"}})).message(),
      "config: environment variable LOCOMEM_BACKEND must be one of local, openai, or cascade, got 'gpu'");
  EXPECT_EQ(c.backend, BackendKind::kLocal);
  EXPECT_EQ(ParseBackendKind("gpu", "--backend").status().message(),
            "config: '--backend' must be one of local, openai, or cascade, got 'gpu'");
  EXPECT_EQ(ParseBackendKind("cascade", "--backend").value(), BackendKind::kCascade);
}

TEST(AgentConfigTest, EnvironmentOverridesBackendAndLlm) {
  auto c = ParseAgentConfig("backend: local");
  ASSERT_TRUE(c.ok());
  ASSERT_TRUE(ApplyEnvOverrides(
                  *c, config::Environment({{"LOCOMEM_BACKEND", "openai"}, {"LOCOMEM_LLM_MODEL", "qwen2-vl"}}))
                  .ok());
  EXPECT_EQ(c->backend, BackendKind::kOpenAi);
  EXPECT_EQ(c->llm.model, "qwen2-vl");
}

TEST(AgentConfigTest, BackendFactoryBuildsLocalAndOpenAi) {
  AgentConfig c;
  auto local = MakePerceptionBackend(BackendKind::kLocal, c);
  ASSERT_TRUE(local.ok()) << local.status().ToString();
  EXPECT_EQ((*local)->name(), "local");
  auto openai = MakePerceptionBackend(BackendKind::kOpenAi, c);
  ASSERT_TRUE(openai.ok()) << openai.status().ToString();
  EXPECT_EQ((*openai)->name(), "openai");
  EXPECT_EQ(MakePerceptionBackend(BackendKind::kCascade, c).status().code(), StatusCode::kInvalidArgument);
  c.llm.max_tokens = 0;
  EXPECT_FALSE(MakePerceptionBackend(BackendKind::kOpenAi, c).ok());
}

TEST(AgentConfigTest, GuardFactoryLoadsThePolicyFile) {
  AgentConfig c;
  EXPECT_TRUE(MakeSafetyGuard(c).ok());
  c.guard_policy_file = "/nonexistent/policy.yaml";
  EXPECT_EQ(MakeSafetyGuard(c).status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace locomem::agent
