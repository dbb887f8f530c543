// The configuration layer (common/config): one message format for unknown
// keys and bad values, typed getters with ranges and enums, the recorder
// behind --print-config, environment snapshots, and the shared stm:/ltm:
// sections both services parse.
#include <gtest/gtest.h>

#include "locomem/config/environment.h"
#include "locomem/config/section.h"
#include "locomem/service/memory_sections.h"

namespace locomem::config {
namespace {

Section Doc(const std::string& yaml, Recorder* recorder = nullptr) {
  auto root = ParseYaml(yaml, "test.yaml");
  EXPECT_TRUE(root.ok()) << root.status().ToString();
  return Section::Root(*root, "test.yaml", recorder);
}

TEST(ConfigSection, UnknownKeysNameTheDottedPathTheKnownKeysAndThePosition) {
  const Section doc = Doc("ltm:\n  hnsw:\n    m: 16\n    mm: 3\n");
  const Status s = doc.Child("ltm").Child("hnsw").CheckKeys({"m", "ef_construction", "ef_search"});
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(s.message(),
            "config: unknown key 'ltm.hnsw.mm' (known: m, ef_construction, ef_search) at test.yaml:4:5");
  EXPECT_TRUE(doc.Child("ltm").Child("hnsw").CheckKeys({"m", "mm"}).ok());
  EXPECT_TRUE(doc.Child("absent").CheckKeys({}).ok());
  EXPECT_EQ(Doc("ltm: [1]\n").Child("ltm").CheckKeys({"index"}).message(),
            "config: 'ltm' must be a mapping, got '<list>' at test.yaml:1:6");
}

TEST(ConfigSection, TypedGettersCheckTypeRangeAndEnum) {
  const Section doc =
      Doc("n: 3\nx: 0.5\nflag: yes\nname: abc\nlist: [a, b]\nbad: [1]\nsecs: 1.5\nms: 250\n"
          "m: x\nbig: 300\nsync: fast\n");
  int n = 0;
  double x = 0;
  bool flag = false;
  std::string name;
  std::vector<std::string> list;
  std::chrono::milliseconds secs{0}, ms{0};
  EXPECT_TRUE(doc.Int("n", &n).ok());
  EXPECT_TRUE(doc.Double("x", &x, 0, 1).ok());
  EXPECT_TRUE(doc.Bool("flag", &flag).ok());
  EXPECT_TRUE(doc.String("name", &name).ok());
  EXPECT_TRUE(doc.StringList("list", &list).ok());
  EXPECT_TRUE(doc.Seconds("secs", &secs).ok());
  EXPECT_TRUE(doc.Millis("ms", &ms).ok());
  EXPECT_EQ(n, 3);
  EXPECT_DOUBLE_EQ(x, 0.5);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "abc");
  EXPECT_EQ(list, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(secs.count(), 1500);
  EXPECT_EQ(ms.count(), 250);
  // Absent keys keep the default.
  n = 7;
  EXPECT_TRUE(doc.Int("absent", &n).ok());
  EXPECT_EQ(n, 7);

  std::size_t m = 16;
  EXPECT_EQ(doc.Int("m", &m, 2, 256).message(),
            "config: 'm' must be an integer in [2, 256], got 'x' at test.yaml:9:4");
  EXPECT_EQ(m, 16u);
  EXPECT_EQ(doc.Int("big", &m, 2, 256).message(),
            "config: 'big' must be an integer in [2, 256], got '300' at test.yaml:10:6");
  EXPECT_EQ(doc.String("bad", &name).message(),
            "config: 'bad' must be a string, got '<list>' at test.yaml:6:6");
  EXPECT_EQ(doc.Double("x", &x, 1, 2).message(),
            "config: 'x' must be a number in [1, 2], got '0.5' at test.yaml:2:4");
  memory::SyncMode sync = memory::SyncMode::kFull;
  EXPECT_EQ(doc.Enum("sync", &sync, service::SyncModeNames()).message(),
            "config: 'sync' must be one of full or normal, got 'fast' at test.yaml:11:7");
}

TEST(ConfigSection, TheSharedLtmSectionTakesHnswKeysAndRejectsTyposInTheOneFormat) {
  memory::LtmConfig ltm;
  ASSERT_TRUE(service::ParseLtmSection(
                  Doc("ltm:\n  index: hnsw\n  hnsw: {m: 24, ef_search: 80}\n").Child("ltm"), &ltm)
                  .ok());
  EXPECT_EQ(ltm.index, memory::IndexKind::kHnsw);
  EXPECT_EQ(ltm.hnsw.m, 24u);
  EXPECT_EQ(ltm.hnsw.ef_search, 80u);
  const Status typo = service::ParseLtmSection(Doc("ltm:\n  hnsw: {mm: 3}\n").Child("ltm"), &ltm);
  EXPECT_EQ(typo.message(),
            "config: unknown key 'ltm.hnsw.mm' (known: m, ef_construction, ef_search, initial_capacity) at "
            "test.yaml:2:10");
  memory::StmConfig stm;
  EXPECT_EQ(
      service::ParseStmSection(Doc("stm: {shard: 2}\n").Child("stm"), &stm)
          .message()
          .rfind("config: unknown key 'stm.shard' (known: store, postgres_connections, retention_seconds,",
                 0),
      0u);
}

TEST(ConfigSection, TheLtmStoreIsSqliteOrPostgresWithADsnFromTheFileOrTheEnvironment) {
  memory::LtmConfig ltm;
  EXPECT_EQ(ltm.store, memory::StoreKind::kSqlite);
  ASSERT_TRUE(
      service::ParseLtmSection(Doc("ltm:\n  store: postgres\n  postgres:\n    dsn: host=db dbname=ltm\n"
                                   "    connect_timeout_seconds: 3\n")
                                   .Child("ltm"),
                               &ltm)
          .ok());
  EXPECT_EQ(ltm.store, memory::StoreKind::kPostgres);
  EXPECT_EQ(ltm.postgres.dsn, "host=db dbname=ltm");
  EXPECT_EQ(ltm.postgres.connect_timeout_seconds, 3);
  ASSERT_TRUE(service::ApplyLtmEnv(Environment({{"LOCOMEM_PG_DSN", "host=other"}}), &ltm).ok());
  EXPECT_EQ(ltm.postgres.dsn, "host=other");
  EXPECT_TRUE(memory::ValidateLtmConfig(ltm).ok());
  ltm.postgres.dsn.clear();
  EXPECT_EQ(memory::ValidateLtmConfig(ltm).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(
      service::ParseLtmSection(Doc("ltm:\n  postgres: {url: x}\n").Child("ltm"), &ltm).message(),
      "config: unknown key 'ltm.postgres.url' (known: dsn, connect_timeout_seconds, max_lag_seconds) at "
      "test.yaml:2:14");
  EXPECT_EQ(service::ParseLtmSection(Doc("ltm:\n  store: mysql\n").Child("ltm"), &ltm).message(),
            "config: 'ltm.store' must be one of sqlite or postgres, got 'mysql' at test.yaml:2:10");
}

TEST(ConfigRecorder, DumpsCurrentValuesAndRedactsSecrets) {
  Recorder recorder;
  const Section doc = Doc("llm:\n  model: gpt\n  api_key: sk-live-0123456789\n", &recorder);
  std::string model, key, empty_key;
  int workers = 4;
  ASSERT_TRUE(doc.Child("llm").String("model", &model).ok());
  ASSERT_TRUE(doc.Child("llm").Secret("api_key", &key).ok());
  ASSERT_TRUE(doc.Child("embedder").Secret("api_key", &empty_key).ok());
  ASSERT_TRUE(doc.Child("server").Int("workers", &workers).ok());
  model = "overridden";  // e.g. by the environment after parsing
  const std::string dump = recorder.Dump();
  EXPECT_EQ(dump.find("sk-live"), std::string::npos) << dump;
  auto back = YAML::Load(dump);
  EXPECT_EQ(back["llm"]["model"].as<std::string>(), "overridden");
  EXPECT_EQ(back["llm"]["api_key"].as<std::string>(), "<redacted>");
  EXPECT_EQ(back["embedder"]["api_key"].as<std::string>(), "");
  EXPECT_EQ(back["server"]["workers"].as<int>(), 4);
}

TEST(ConfigEnvironment, OverridesNameTheVariable) {
  const Environment env(
      {{"LOCOMEM_TEST_INT", "42"}, {"LOCOMEM_TEST_BAD", "4x2"}, {"LOCOMEM_TEST_EMPTY", ""}});
  int n = 0;
  EXPECT_TRUE(env.Override("LOCOMEM_TEST_INT", &n).ok());
  EXPECT_EQ(n, 42);
  EXPECT_EQ(env.Override("LOCOMEM_TEST_BAD", &n).message(),
            "config: environment variable LOCOMEM_TEST_BAD must be an integer, got '4x2'");
  std::string s = "kept";
  EXPECT_TRUE(env.Override("LOCOMEM_TEST_EMPTY", &s).ok());
  EXPECT_EQ(s, "kept");
  memory::IndexKind index = memory::IndexKind::kExact;
  EXPECT_EQ(Environment({{"LOCOMEM_MEMORY_INDEX", "tree"}})
                .OverrideEnum("LOCOMEM_MEMORY_INDEX", &index, service::IndexKindNames())
                .message(),
            "config: environment variable LOCOMEM_MEMORY_INDEX must be one of exact or hnsw, got 'tree'");
}

TEST(ConfigYaml, MalformedAndMissingFiles) {
  EXPECT_EQ(ParseYaml("a: [1, 2", "bad.yaml").status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(ParseYaml("a: [1, 2", "bad.yaml").status().message().rfind("config: invalid YAML: ", 0), 0u);
  EXPECT_EQ(LoadYamlFile("/nonexistent/x.yaml").status().code(), StatusCode::kNotFound);
}

}  // namespace
}  // namespace locomem::config
