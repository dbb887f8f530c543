// Configuration of locomem-prediction: the committed default file equals the
// built-in defaults, unknown keys are rejected, environment overrides apply.
#include "locomem/prediction/prediction_config.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace locomem::prediction {
namespace {

TEST(PredictionConfig, DefaultFileLoadsAndEqualsBuiltInDefaults) {
  PredictionConfig fromFile;
  const Status s = LoadConfigFile(std::string(LOCOMEM_SOURCE_DIR) + "/config/prediction.yaml", fromFile);
  ASSERT_TRUE(s.ok()) << s.ToString();
  ASSERT_TRUE(ValidateConfig(fromFile).ok());
  const PredictionConfig def;
  EXPECT_EQ(fromFile.server.listen, def.server.listen);
  EXPECT_EQ(fromFile.server.http_listen, def.server.http_listen);
  EXPECT_EQ(fromFile.server.max_receive_bytes, def.server.max_receive_bytes);
  EXPECT_EQ(fromFile.server.workers, def.server.workers);
  EXPECT_EQ(fromFile.server.max_clock_skew_seconds, def.server.max_clock_skew_seconds);
  EXPECT_EQ(fromFile.server.max_event_age_seconds, def.server.max_event_age_seconds);
  EXPECT_EQ(fromFile.server.http_max_connections, def.server.http_max_connections);
  EXPECT_EQ(fromFile.server.http_max_connections_per_client, def.server.http_max_connections_per_client);
  EXPECT_EQ(fromFile.server.http_header_timeout, def.server.http_header_timeout);
  EXPECT_EQ(fromFile.server.http_io_timeout, def.server.http_io_timeout);
  EXPECT_EQ(fromFile.server.http_min_body_bytes_per_second, def.server.http_min_body_bytes_per_second);
  EXPECT_EQ(fromFile.server.http_keep_alive_timeout, def.server.http_keep_alive_timeout);
  EXPECT_EQ(fromFile.server.image_threads, 1);
  EXPECT_EQ(def.server.image_threads, 1);
  EXPECT_TRUE(fromFile.memory.address.embedded());
  EXPECT_EQ(fromFile.memory.address.ToString(), "embedded");
  EXPECT_EQ(fromFile.memory.embedded.stm.retention_seconds, 45.0);
  EXPECT_EQ(fromFile.memory.embedded.ltm.default_top_k, 5);
  EXPECT_EQ(fromFile.memory.embedded.ltm.weight_similarity, 0.65);
  EXPECT_EQ(fromFile.memory.embedded.ltm.decay_rate_routine, 0.03);
  const auto& p = fromFile.agent.pipeline;
  EXPECT_EQ(p.condition, agent::Condition::kStmLtm);
  EXPECT_EQ(p.clarity_w_vagueness, 0.3);
  EXPECT_EQ(p.clarity_w_discrepancy, 0.5);
  EXPECT_EQ(p.clarity_w_confidence, 0.2);
  EXPECT_EQ(p.threshold_base, 0.35);
  EXPECT_EQ(p.threshold_step, 0.01);
  EXPECT_EQ(p.threshold_max, 0.75);
  EXPECT_EQ(p.ltm_top_k, 5);
  EXPECT_EQ(p.guard_window_seconds, 45.0);
  const agent::GuardThresholds guard_defaults;
  EXPECT_EQ(fromFile.agent.guard_thresholds.uncertain_previous_below,
            guard_defaults.uncertain_previous_below);
  EXPECT_EQ(fromFile.agent.guard_thresholds.clear_max_vagueness, guard_defaults.clear_max_vagueness);
  EXPECT_EQ(fromFile.agent.guard_thresholds.clear_max_discrepancy, guard_defaults.clear_max_discrepancy);
  EXPECT_EQ(fromFile.agent.guard_thresholds.clear_min_confidence, guard_defaults.clear_min_confidence);
  EXPECT_EQ(fromFile.agent.guard_thresholds.replacement_floor, guard_defaults.replacement_floor);
  EXPECT_EQ(fromFile.agent.llm.model, "gpt-4o");
  EXPECT_EQ(fromFile.agent.llm.max_tokens, 600);
  EXPECT_EQ(fromFile.agent.llm.temperature_perceive, 0.7);
  EXPECT_EQ(fromFile.agent.llm.temperature_refine, 0.5);
  EXPECT_EQ(fromFile.agent.backend, agent::BackendKind::kLocal);
  // Place memory, self-labels and the local backend's calibration.
  const agent::PipelineConfig pdef;
  EXPECT_EQ(p.place_top_k, pdef.place_top_k);
  EXPECT_EQ(p.self_label_max_vagueness, pdef.self_label_max_vagueness);
  EXPECT_EQ(p.self_label_max_discrepancy, pdef.self_label_max_discrepancy);
  EXPECT_EQ(p.self_label_min_confidence, pdef.self_label_min_confidence);
  EXPECT_EQ(p.conflict_min_events, pdef.conflict_min_events);
  EXPECT_EQ(p.conflict_similarity, pdef.conflict_similarity);
  const agent::local::LocalBackendConfig l = fromFile.agent.local, ldef;
  EXPECT_EQ(l.place_floor, ldef.place_floor);
  EXPECT_EQ(l.place_span, ldef.place_span);
  EXPECT_EQ(l.place_kernel, ldef.place_kernel);
  EXPECT_EQ(l.place_voters, ldef.place_voters);
  EXPECT_EQ(l.ltm_labelled_vote, ldef.ltm_labelled_vote);
  EXPECT_EQ(l.ltm_self_labelled_vote, ldef.ltm_self_labelled_vote);
  EXPECT_EQ(l.ltm_unlabelled_vote, ldef.ltm_unlabelled_vote);
  EXPECT_EQ(l.ltm_text_floor, ldef.ltm_text_floor);
  EXPECT_EQ(l.ltm_image_floor, ldef.ltm_image_floor);
  EXPECT_EQ(l.analysis_side, ldef.analysis_side);
  EXPECT_EQ(l.fusion_model, nullptr);  // the built-in cold default
}

TEST(PredictionConfig, UnknownKeysAreRejectedWithTheirPath) {
  for (const char* yaml :
       {"serverr: {}\n", "server:\n  listn: 1\n", "memory:\n  ltm:\n    weights:\n      simlarity: 1\n",
        "agent:\n  colour: red\n"}) {
    PredictionConfig cfg;
    const Status s = LoadConfigText(yaml, cfg);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << yaml;
  }
  PredictionConfig cfg;
  const Status s = LoadConfigText("server:\n  workers: many\n", cfg);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
}

TEST(PredictionConfig, ValuesAndValidation) {
  // Named defaults, not temporaries: GCC 12 at -O3 reports a false
  // maybe-uninitialized for a temporary config's strings (GCC bug 107138).
  const PredictionConfig defaults;
  PredictionConfig cfg;
  ASSERT_TRUE(
      LoadConfigText("server:\n  workers: 7\n  http_listen: ''\nmemory:\n  address: 10.0.0.5:50061\n", cfg)
          .ok());
  EXPECT_EQ(cfg.server.workers, 7);
  EXPECT_TRUE(cfg.server.http_listen.empty());
  EXPECT_EQ(cfg.memory.address.remote_target(), "10.0.0.5:50061");
  EXPECT_TRUE(ValidateConfig(cfg).ok());
  cfg.memory.address = MemoryAddress::FromText("nowhere");
  EXPECT_FALSE(ValidateConfig(cfg).ok());
  cfg = defaults;
  cfg.logging.format = "xml";
  EXPECT_FALSE(ValidateConfig(cfg).ok());
  cfg = defaults;
  cfg.server.workers = 0;
  EXPECT_FALSE(ValidateConfig(cfg).ok());
  cfg = defaults;
  ASSERT_TRUE(LoadConfigText("server:\n  image_threads: 3\n", cfg).ok());
  EXPECT_EQ(cfg.server.image_threads, 3);
  EXPECT_TRUE(ValidateConfig(cfg).ok());
  cfg.server.image_threads = 0;
  const Status zero = ValidateConfig(cfg);
  EXPECT_EQ(zero.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(zero.message().find("server.image_threads"), std::string::npos) << zero.ToString();
}

TEST(PredictionConfig, TheGuardWindowFollowsTheStmWindowUnlessSet) {
  PredictionConfig def;
  ASSERT_TRUE(LoadConfigText("server:\n  workers: 2\n", def).ok());
  EXPECT_DOUBLE_EQ(def.agent.pipeline.guard_window_seconds, 45.0);
  PredictionConfig follows;
  ASSERT_TRUE(LoadConfigText("memory:\n  stm:\n    retention_seconds: 30\n", follows).ok());
  EXPECT_DOUBLE_EQ(follows.agent.pipeline.guard_window_seconds, 30.0);
  PredictionConfig own;
  ASSERT_TRUE(
      LoadConfigText("memory:\n  stm:\n    retention_seconds: 30\nagent:\n  guard:\n    window_seconds: 20\n",
                     own)
          .ok());
  EXPECT_DOUBLE_EQ(own.agent.pipeline.guard_window_seconds, 20.0);
  PredictionConfig bad;
  EXPECT_FALSE(LoadConfigText("agent:\n  guard:\n    replacement_floor: 1.5\n", bad).ok());
}

TEST(PredictionConfig, EnvironmentOverridesTheFile) {
  PredictionConfig cfg;
  ASSERT_TRUE(LoadConfigText("server:\n  workers: 2\n", cfg).ok());
  const Status s = ApplyEnvironment(cfg, config::Environment({{"LOCOMEM_WORKERS", "5"},
                                                              {"LOCOMEM_IMAGE_THREADS", "2"},
                                                              {"LOCOMEM_MEMORY", "127.0.0.1:1"}}));
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(cfg.server.workers, 5);
  EXPECT_EQ(cfg.server.image_threads, 2);
  EXPECT_EQ(cfg.memory.address.remote_target(), "127.0.0.1:1");
  const Status bad = ApplyEnvironment(cfg, config::Environment({{"LOCOMEM_WORKERS", "lots"}}));
  EXPECT_EQ(bad.message(), "config: environment variable LOCOMEM_WORKERS must be an integer, got 'lots'");
}

TEST(PredictionConfig, MemoryAddressIsTheEmbeddedStoreOrARemoteTarget) {
  PredictionConfig cfg;
  config::Recorder recorder;
  ASSERT_TRUE(LoadConfigText("memory:\n  address: embedded\n", cfg, &recorder).ok());
  EXPECT_TRUE(cfg.memory.address.embedded());
  EXPECT_EQ(cfg.memory.address.remote_target(), "");
  // A remote target, from the environment; --print-config shows the address in force.
  ASSERT_TRUE(ApplyEnvironment(cfg, config::Environment({{"LOCOMEM_MEMORY", "dns:///memory:50061"}})).ok());
  EXPECT_FALSE(cfg.memory.address.embedded());
  EXPECT_EQ(cfg.memory.address.remote_target(), "dns:///memory:50061");
  EXPECT_NE(recorder.Dump().find("address: dns:///memory:50061"), std::string::npos) << recorder.Dump();
  EXPECT_TRUE(MemoryAddress::FromText("embedded").embedded());
  EXPECT_EQ(MemoryAddress::FromText("127.0.0.1:50061").ToString(), "127.0.0.1:50061");
  EXPECT_EQ(MemoryAddress().ToString(), "embedded");
}

TEST(PredictionConfig, BadBackendSpellingNamesTheFileAndLine) {
  PredictionConfig cfg;
  EXPECT_EQ(LoadConfigText("agent:\n  backend: llm\n", cfg).message(),
            "config: 'agent.backend' must be one of local, openai, or cascade, got 'llm' at line 2:12");
  EXPECT_EQ(
      ApplyEnvironment(cfg, config::Environment({{"LOCOMEM_BACKEND", "llm"}})).message(),
      "config: environment variable LOCOMEM_BACKEND must be one of local, openai, or cascade, got 'llm'");
}

TEST(PredictionConfig, HostPort) {
  EXPECT_EQ(SplitHostPort("127.0.0.1:8080")->second, 8080);
  EXPECT_EQ(SplitHostPort("[::1]:50051")->first, "::1");
  EXPECT_FALSE(SplitHostPort("localhost").ok());
  EXPECT_FALSE(SplitHostPort("host:99999").ok());
  EXPECT_FALSE(SplitHostPort("host:http").ok());
}

}  // namespace
}  // namespace locomem::prediction
