// The configuration as a user meets it, through the real binaries: every
// section rejects an unknown key in the one `config:` format, the prediction
// service's embedded memory takes locomem-memory's `ltm.hnsw.*` keys, the
// entry points apply environment overrides, and --print-config shows the
// effective values with secrets redacted.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "support/process.h"

namespace locomem::prediction {
namespace {

using locomem::testing::BinaryPath;
using locomem::testing::ChildProcess;

constexpr const char* kLlmKey = "sk-test-llm-key-0123456789abcdef";
constexpr const char* kMemoryToken = "memory-link-token-0123456789abcdef";
constexpr const char* kApiToken = "api-token-0123456789abcdefghij";

class ConfigCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/locomem-config-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path) << text;
    return path;
  }

  struct Outcome {
    int code = -1;
    std::string out;  ///< stdout
    std::string log;  ///< stderr
  };

  Outcome Run(const std::string& binary, std::vector<std::string> args,
              std::map<std::string, std::string> env = {}) {
    ChildProcess::Options o = ChildProcess::Options::Command(BinaryPath(binary), std::move(args),
                                                             dir_ + "/run" + std::to_string(runs_) + ".log");
    o.stdout_file = dir_ + "/run" + std::to_string(runs_) + ".out";
    ++runs_;
    o.env = std::move(env);
    auto child = ChildProcess::Start(o);
    Outcome r;
    if (!child) return r;
    r.code = child->Wait(std::chrono::seconds(60)).value_or(-1);
    r.log = child->Log();
    std::ifstream in(o.stdout_file);
    r.out.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return r;
  }

  static constexpr const char* kPrediction = "services/prediction/locomem-prediction";
  static constexpr const char* kMemory = "services/memory/locomem-memory";
  std::string dir_;
  int runs_ = 0;
};

TEST_F(ConfigCli, EverySectionRejectsAnUnknownKeyInTheOneFormat) {
  struct Case {
    const char* binary;
    const char* yaml;
    const char* message;
  };
  const Case cases[] = {
      {kPrediction, "serverr: {}\n", "config: unknown key 'serverr' (known: server, logging, memory,"},
      {kPrediction, "server:\n  listn: x\n", "config: unknown key 'server.listn' (known: listen,"},
      {kPrediction, "logging:\n  colour: red\n",
       "config: unknown key 'logging.colour' (known: format, level)"},
      {kPrediction, "memory:\n  adress: x\n", "config: unknown key 'memory.adress' (known: address,"},
      {kPrediction, "memory:\n  remote:\n    tls: {ca: x}\n",
       "config: unknown key 'memory.remote.tls.ca' (known: ca_file, cert_file, key_file, server_name)"},
      {kPrediction, "memory:\n  stm:\n    shard: 2\n",
       "config: unknown key 'memory.stm.shard' (known: store, postgres_connections, retention_seconds,"},
      {kPrediction, "memory:\n  ltm:\n    hnsw: {mm: 3}\n",
       "config: unknown key 'memory.ltm.hnsw.mm' (known: m, ef_construction, ef_search, initial_capacity)"},
      {kPrediction, "frames:\n  side: 3\n", "config: unknown key 'frames.side' (known: max_encoded_bytes,"},
      {kPrediction, "agent:\n  colour: red\n", "config: unknown key 'agent.colour' (known: condition,"},
      {kPrediction, "agent:\n  llm: {modle: x}\n", "config: unknown key 'agent.llm.modle' (known: base_url,"},
      {kPrediction, "agent:\n  cascade: {polcy: always}\n",
       "config: unknown key 'agent.cascade.polcy' (known: policy,"},
      {kPrediction, "agent:\n  speech: {openai: {key: x}}\n",
       "config: unknown key 'agent.speech.openai.key' (known: "},
      {kPrediction, "security:\n  tls: {certfile: x}\n",
       "config: unknown key 'security.tls.certfile' (known: cert_file,"},
      {kMemory, "lisen: x\n", "config: unknown key 'lisen' (known: listen, db,"},
      {kMemory, "stm:\n  shard: 2\n",
       "config: unknown key 'stm.shard' (known: store, postgres_connections, retention_seconds,"},
      {kMemory, "ltm:\n  hnsw: {mm: 3}\n",
       "config: unknown key 'ltm.hnsw.mm' (known: m, ef_construction, ef_search, initial_capacity)"},
      {kMemory, "security:\n  rate_limit: {clients: {}}\n",
       "config: unknown key 'security.rate_limit.clients' (known: client, session, max_keys)"},
  };
  for (const Case& c : cases) {
    const std::string file = Write("bad.yaml", c.yaml);
    const Outcome r = Run(c.binary, {"--config", file, "--print-config"});
    EXPECT_EQ(r.code, 2) << c.yaml << r.log;
    EXPECT_NE(r.log.find(c.message), std::string::npos) << c.yaml << "\n" << r.log;
    EXPECT_NE(r.log.find(" at " + file + ":"), std::string::npos) << r.log;  // file:line:column
  }
  // A bad value, in the same format.
  const std::string file = Write("bad.yaml", "memory:\n  ltm:\n    hnsw: {m: many}\n");
  const Outcome r = Run(kPrediction, {"--config", file, "--print-config"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(
      r.log.find("config: 'memory.ltm.hnsw.m' must be an integer >= 0, got 'many' at " + file + ":3:15"),
      std::string::npos)
      << r.log;
}

// --print-config names the fusion model in force where a namespace has none
// stored: the built-in cold default, or the model file's; a bad model file and
// a hand-set weight are refused with the key's path.
TEST_F(ConfigCli, PrintConfigNamesTheFusionModelInForce) {
  const Outcome cold = Run(kPrediction, {"--print-config"});
  ASSERT_EQ(cold.code, 0) << cold.log;
  EXPECT_NE(cold.out.find("# fusion model where the namespace has none stored in LTM: cold-default-"),
            std::string::npos)
      << cold.out;
  const std::string model = Write("model.json", R"({"format": "locomem.fusion.v1", "id": "site-7-offline",
    "weights": {"clear_command": 1, "contested_command": 1, "vague_command": 1, "frame_cues": 1,
                "frame_model": 1, "stm_prior": 1, "weak_place": 1, "strong_place": 1, "retrieved": 1},
    "temperature": 0.5, "conflict_slope": 1, "hazard_cost": 2, "source_floor": 0.02})");
  const Outcome filed = Run(
      kPrediction, {"--config", Write("m.yaml", "agent:\n  local:\n    fusion_model_file: " + model + "\n"),
                    "--print-config"});
  ASSERT_EQ(filed.code, 0) << filed.log;
  EXPECT_NE(filed.out.find("none stored in LTM: site-7-offline:"), std::string::npos) << filed.out;
  const Outcome bad = Run(kPrediction, {"--config",
                                        Write("b.yaml", "agent:\n  local:\n    fusion_model_file: " +
                                                            Write("bad.json", "{\"format\": 3}") + "\n"),
                                        "--print-config"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.log.find("agent.local.fusion_model_file"), std::string::npos) << bad.log;
  const Outcome hand =
      Run(kPrediction,
          {"--config", Write("h.yaml", "agent:\n  local:\n    command_weight: 2\n"), "--print-config"});
  EXPECT_EQ(hand.code, 2);
  EXPECT_NE(hand.log.find("command_weight"), std::string::npos) << hand.log;
}

TEST_F(ConfigCli, ThePredictionServiceEmbeddedMemoryTakesTheMemoryServiceLtmKeys) {
  const Outcome pred = Run(kPrediction, {"--config",
                                         Write("p.yaml",
                                               "memory:\n"
                                               "  ltm:\n"
                                               "    index: hnsw\n"
                                               "    hnsw: {m: 24, ef_construction: 150, ef_search: 77}\n"),
                                         "--print-config"});
  ASSERT_EQ(pred.code, 0) << pred.log;
  const YAML::Node p = YAML::Load(pred.out)["memory"]["ltm"];
  EXPECT_EQ(p["index"].as<std::string>(), "hnsw");
  EXPECT_EQ(p["hnsw"]["m"].as<int>(), 24);
  EXPECT_EQ(p["hnsw"]["ef_construction"].as<int>(), 150);
  EXPECT_EQ(p["hnsw"]["ef_search"].as<int>(), 77);

  // The same section at the top level is locomem-memory's: both print the same ltm.
  const std::string top =
      "ltm:\n"
      "  index: hnsw\n"
      "  hnsw: {m: 24, ef_construction: 150, ef_search: 77}\n";
  const Outcome mem = Run(kMemory, {"--config", Write("m.yaml", top), "--print-config"});
  ASSERT_EQ(mem.code, 0) << mem.log << top;
  EXPECT_EQ(YAML::Dump(YAML::Load(mem.out)["ltm"]), YAML::Dump(p));
}

TEST_F(ConfigCli, PredictionPrintConfigShowsOverridesAndRedactsSecrets) {
  const std::string key_file = Write("tls.key", "-----BEGIN PRIVATE KEY-----\nsecret\n");
  const std::string file =
      Write("p.yaml", std::string("server:\n  workers: 2\nagent:\n  llm:\n    api_key: ") + kLlmKey +
                          "\n    model: from-file\nsecurity:\n  tls:\n    key_file: " + key_file + "\n");
  const Outcome r = Run(kPrediction, {"--config", file, "--print-config", "--listen", "127.0.0.1:50999"},
                        {{"LOCOMEM_WORKERS", "7"},
                         {"LOCOMEM_LLM_MODEL", "from-env"},
                         {"LOCOMEM_MEMORY_TOKEN", kMemoryToken},
                         {"LOCOMEM_API_TOKENS", std::string("ops:admin:") + kApiToken},
                         {"LOCOMEM_MEMORY_INDEX", "ignored-by-prediction"},
                         {"LOCOMEM_LLM_API_KEY", ""},
                         {"OPENAI_API_KEY", ""}});
  ASSERT_EQ(r.code, 0) << r.log;
  for (const char* secret : {kLlmKey, kMemoryToken, kApiToken, "BEGIN PRIVATE KEY"}) {
    EXPECT_EQ(r.out.find(secret), std::string::npos) << secret << "\n" << r.out;
    EXPECT_EQ(r.log.find(secret), std::string::npos) << secret << "\n" << r.log;
  }
  const YAML::Node c = YAML::Load(r.out);
  EXPECT_EQ(c["server"]["workers"].as<int>(), 7);                         // env over file
  EXPECT_EQ(c["server"]["listen"].as<std::string>(), "127.0.0.1:50999");  // flag over defaults
  EXPECT_EQ(c["agent"]["llm"]["model"].as<std::string>(), "from-env");
  EXPECT_EQ(c["agent"]["llm"]["api_key"].as<std::string>(), "<redacted>");
  EXPECT_EQ(c["agent"]["embedder"]["openai"]["api_key"].as<std::string>(), "");
  EXPECT_EQ(c["memory"]["remote"]["token"].as<std::string>(), "<redacted>");
  EXPECT_EQ(c["security"]["api_tokens"].as<std::string>(), "<redacted>");
  EXPECT_EQ(c["security"]["tls"]["key_file"].as<std::string>(), key_file);  // the path, never the key
  EXPECT_EQ(c["memory"]["ltm"]["index"].as<std::string>(), "exact");
}

TEST_F(ConfigCli, MemoryPrintConfigShowsOverridesAndRedactsSecrets) {
  const std::string file = Write("m.yaml", "listen: 127.0.0.1:50062\nltm:\n  index: exact\n");
  const Outcome r = Run(kMemory, {"--config", file, "--print-config"},
                        {{"LOCOMEM_MEMORY_INDEX", "hnsw"},
                         {"LOCOMEM_MEMORY_MAINTENANCE_INTERVAL", "2.5"},
                         {"LOCOMEM_API_TOKENS", std::string("ops:admin:") + kApiToken}});
  ASSERT_EQ(r.code, 0) << r.log;
  EXPECT_EQ(r.out.find(kApiToken), std::string::npos) << r.out;
  const YAML::Node c = YAML::Load(r.out);
  EXPECT_EQ(c["listen"].as<std::string>(), "127.0.0.1:50062");
  EXPECT_EQ(c["ltm"]["index"].as<std::string>(), "hnsw");
  EXPECT_DOUBLE_EQ(c["maintenance_interval_seconds"].as<double>(), 2.5);
  EXPECT_EQ(c["security"]["api_tokens"].as<std::string>(), "<redacted>");
  // A variable that does not parse stops the service in the same format.
  const Outcome bad = Run(kMemory, {"--print-config"}, {{"LOCOMEM_MEMORY_SYNC", "sometimes"}});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(
      bad.log.find("config: environment variable LOCOMEM_MEMORY_SYNC must be one of full or normal, got "
                   "'sometimes'"),
      std::string::npos)
      << bad.log;
}

// What --print-config prints is a configuration file that reads back as the
// same configuration (the decision records store it for replays), secrets
// redacted included; a real secret in the file is refused.
TEST_F(ConfigCli, ThePrintedConfigurationReadsBackAsTheSame) {
  const std::map<std::string, std::string> env = {
      {"LOCOMEM_MEMORY_TOKEN", kMemoryToken}, {"LOCOMEM_API_TOKENS", std::string("ops:admin:") + kApiToken}};
  const std::string file = Write("p.yaml",
                                 "decisions:\n  prune_interval_s: 120\nagent:\n  llm:\n    extra_headers: "
                                 "[\"X-Site: a\"]\n");
  for (const char* binary : {kPrediction, kMemory}) {
    const bool prediction = std::string(binary) == kPrediction;
    const Outcome first = Run(binary,
                              prediction ? std::vector<std::string>{"--config", file, "--print-config"}
                                         : std::vector<std::string>{"--print-config"},
                              env);
    ASSERT_EQ(first.code, 0) << binary << first.log;
    // The trailing comment line names the fusion model; the rest is the file.
    const std::string printed = first.out.substr(0, first.out.find("\n#") + 1);
    const Outcome again = Run(binary, {"--config", Write("printed.yaml", printed), "--print-config"}, env);
    ASSERT_EQ(again.code, 0) << binary << again.log << "\n" << printed;
    EXPECT_EQ(again.out, first.out) << binary;
    if (prediction) {
      const YAML::Node c = YAML::Load(printed);
      EXPECT_EQ(c["decisions"]["prune_interval_s"].as<int>(), 120);
      ASSERT_TRUE(c["agent"]["llm"]["extra_headers"].IsSequence());
      EXPECT_EQ(c["agent"]["llm"]["extra_headers"][0].as<std::string>(), "<redacted>");
    }
  }
  // A key printed redacted is not read back as the key "<redacted>".
  const Outcome keyed = Run(kPrediction, {"--print-config"}, {{"LOCOMEM_LLM_API_KEY", kLlmKey}});
  ASSERT_EQ(keyed.code, 0) << keyed.log;
  ASSERT_EQ(YAML::Load(keyed.out)["agent"]["llm"]["api_key"].as<std::string>(), "<redacted>");
  const std::string keyed_file = Write("keyed.yaml", keyed.out.substr(0, keyed.out.find("\n#") + 1));
  const Outcome unkeyed = Run(kPrediction, {"--config", keyed_file, "--print-config"},
                              {{"LOCOMEM_LLM_API_KEY", ""}, {"OPENAI_API_KEY", ""}});
  ASSERT_EQ(unkeyed.code, 0) << unkeyed.log;
  EXPECT_EQ(YAML::Load(unkeyed.out)["agent"]["llm"]["api_key"].as<std::string>(), "");
  const Outcome token =
      Run(kPrediction,
          {"--config", Write("t.yaml", std::string("memory:\n  remote:\n    token: ") + kMemoryToken + "\n"),
           "--print-config"});
  EXPECT_EQ(token.code, 2);
  EXPECT_NE(token.log.find("config: 'memory.remote.token' is a secret, not read from the configuration file: "
                           "set LOCOMEM_MEMORY_TOKEN"),
            std::string::npos)
      << token.log;
}

TEST_F(ConfigCli, TheShippedConfigFilesLoad) {
  const Outcome pred =
      Run(kPrediction,
          {"--config", std::string(LOCOMEM_SOURCE_DIR) + "/config/prediction.yaml", "--print-config"});
  EXPECT_EQ(pred.code, 0) << pred.log;
  EXPECT_TRUE(YAML::Load(pred.out)["agent"]["llm"].IsMap()) << pred.out;
  const Outcome mem =
      Run(kMemory, {"--config", std::string(LOCOMEM_SOURCE_DIR) + "/config/memory.yaml", "--print-config"});
  EXPECT_EQ(mem.code, 0) << mem.log;
  EXPECT_TRUE(YAML::Load(mem.out)["ltm"]["hnsw"].IsMap()) << mem.out;
}

}  // namespace
}  // namespace locomem::prediction
