// The shell examples of README.md and docs/*.md beyond docs/API.md's curl
// blocks (prediction_clients_test.cc), run as written against a real
// locomem-prediction (shipped defaults, one admin token, the decision inputs
// kept) and a real locomem-memory on loopback, on synthetic data:
//   - grpcurl (not packaged in Debian 12): each `-d` body is taken from the
//     command as the shell expands it, parsed with the protobuf JSON parser as
//     the request of the method the line names, and sent through the
//     generated stub to the service, which must accept it;
//   - curl: docs/DECISIONS.md (Examples; docs/SPEECH.md's, tokenless, in
//     prediction_clients_test.cc);
//   - the `locomem` CLI: docs/AGENT.md (predict), docs/DECISIONS.md (every
//     `decisions` subcommand on the service's database), docs/EVALUATION.md
//     (eval, --folds), docs/LOCAL_BACKEND.md (memory import), docs/API.md
//     (memory model show). Synopses run with their optional [...] parts
//     dropped, each alternative of `a|b` and `(A | B)`, placeholders filled.
// Substituted: host:port, $LOCOMEM, $TOKEN, $LOCOMEM_DATASET and <id> (the
// synthetic walk), file and id placeholders; nothing else.
//
// Not run here (one line each, why):
// - AGENT.md `locomem predict --backend openai`: an external LLM API.
// - LOCAL_BACKEND.md `locomem eval --data dev34 ...` (2 lines): splits of the real dataset.
// - DECISIONS.md `locomem-replay ... "$LOCOMEM_DATASET"`: the real dataset (its `decisions replay` runs).
// - SPEECH.md `locomem transcribe` loop: the real dataset (spoken by locomem-synth) and sctk.
// - MEMORY.md `locomem memory migrate --to postgres:...`: PostgreSQL.
// - SECURITY.md `locomem memory --target memory.site-a.internal:50061 --tls-ca ... stats`: a TLS site
//   (its CA, certificates and token file under /etc/locomem); the same flags are run by
//   RemoteMemorySecurity.CliMemoryCommandsSendTlsClientCertificateAndToken (tests/deploy).
// - DEPLOYMENT.md `curl -s localhost:8080/readyz`: after `docker compose up`.
// Prose mentions (`locomem eval` in a sentence) are no examples; their behaviour has its own tests.
#include "doc_examples.h"

#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "locomem/v1/decisions.grpc.pb.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "prediction_test_util.h"
#include "support/ports.h"

namespace locomem::testing {
namespace {

constexpr char kToken[] = "doc-examples-admin-7f3c9a1e5b2d4f60";
constexpr char kFusionJson[] = R"({"kind":"fusion","weights":[0.6,0.4],"bias":0.1})";

std::string Doc(const std::string& name) {
  return ReadAll(std::string(LOCOMEM_SOURCE_DIR) + "/" + name);
}

nlohmann::json Json(const CommandResult& r) {
  return nlohmann::json::parse(r.output, nullptr, false);
}

class DocExamplesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = MakeTempDir("locomem-doc-examples");
    // Files the examples name.
    std::ofstream(work_ + "/frames.jpg", std::ios::binary) << SyntheticGridJpeg(Mode::kLevelGround);
    std::ofstream(work_ + "/grid.jpg", std::ios::binary) << SyntheticGridJpeg(Mode::kLevelGround, 2);
    const auto frames = SyntheticFramesPng(Mode::kStairAscension);
    for (std::size_t i = 0; i < frames.size(); ++i)
      std::ofstream(work_ + "/f" + std::to_string(i + 1) + ".png", std::ios::binary) << frames[i];
    std::ofstream(work_ + "/fusion.json") << kFusionJson;
    const auto walk =
        RunCommand(BinaryPath("synth/locomem-synth") + " --out " + work_ + "/walk --events 6 --seed 7");
    if (walk.exit_code != 0) ADD_FAILURE() << "locomem-synth failed: " << walk.output;
    std::ofstream(work_ + "/p.yaml") << "decisions:\n  keep_inputs: all\n";
    std::ofstream(work_ + "/agent.yaml") << "agent: {}\n";

    memory_port_ = PickFreePort();
    memory_ = ChildProcess::Start(ChildProcess::Options::Command(BinaryPath("services/memory/locomem-memory"),
                                                                 {"--listen", LoopbackAddress(memory_port_),
                                                                  "--db", work_ + "/memory.db"},
                                                                 work_ + "/memory.log"))
                  .release();
    if (memory_ == nullptr || !WaitForPortOpen(memory_port_, std::chrono::seconds(30)))
      ADD_FAILURE() << "locomem-memory did not start";

    // The shipped defaults (clock policy included), the token $TOKEN names,
    // the inputs kept (DECISIONS.md's `decisions.keep_inputs: all`) for
    // `decisions inputs` and `replay`, the database the CLI examples name.
    PredictionServer::Options options;
    options.shipped_clock_policy = true;
    options.db = work_ + "/locomem-prediction.db";
    options.env["LOCOMEM_API_TOKENS"] = std::string("ops:admin:") + kToken;
    options.extra_args = {"--config", work_ + "/p.yaml"};
    server_ = PredictionServer::Start(options).release();
    if (server_ == nullptr) return;
    std::filesystem::create_symlink(work_ + "/locomem-prediction.db", work_ + "/ltm.db");
    // The answers the examples look up: evt-0001 of worker-7, and climbs
    // down a ladder (CDwn) without memory, which the local backend asks to
    // confirm (a vertical ladder is as likely).
    Seed("worker-7", "evt-0001", "I'm walking forward", Mode::kLevelGround);
    for (int i = 0; i < 3; ++i)
      Seed("worker-9", "", "I'm climbing down the ladder", Mode::kConstructionLadderDown, v1::NO_MEM);
  }
  static void TearDownTestSuite() {
    delete server_;
    server_ = nullptr;
    delete memory_;
    memory_ = nullptr;
    std::error_code ignored;
    std::filesystem::remove_all(work_, ignored);
  }
  void SetUp() override {
    ASSERT_NE(server_, nullptr);
    ASSERT_NE(memory_, nullptr);
  }

  static void Seed(const std::string& session, const std::string& event_id, const std::string& command,
                   Mode mode, v1::Condition condition = v1::CONDITION_UNSPECIFIED) {
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    auto request = MakeRequest(session, now, command, mode);
    request.set_event_id(event_id);
    request.set_condition(condition);
    grpc::ClientContext ctx;
    ctx.set_deadline(DeadlineIn(60));
    ctx.AddMetadata("authorization", std::string("Bearer ") + kToken);
    v1::PredictResult result;
    const auto s = server_->Stub()->Predict(&ctx, request, &result);
    if (!s.ok()) ADD_FAILURE() << "seed: " << s.error_message() << "\n" << server_->process().Log();
  }

  /// The command with only the placeholders substituted.
  static std::string Substitute(std::string command) {
    command = ReplaceAll(command, "TOKEN=...", std::string("TOKEN=") + kToken);
    command = ReplaceAll(command, "127.0.0.1:50051", server_->grpc_address());
    command = ReplaceAll(command, "127.0.0.1:50061", LoopbackAddress(memory_port_));
    return command;
  }

  /// Runs one command of a doc in the work directory (locomem on PATH, $LOCOMEM set).
  static CommandResult Run(const std::string& command) {
    const std::string prelude =
        "export PATH=" + std::filesystem::path(BinaryPath("clients/cli/locomem")).parent_path().string() +
        ":$PATH\nexport LOCOMEM=" + server_->http_base() + "\nTOKEN=" + kToken +
        "\nexport LOCOMEM_DATASET=walk\n";
    return RunBash(work_, prelude, Substitute(command), work_ + "/example" + std::to_string(++runs_) + ".sh");
  }

  static PredictionServer* server_;
  static ChildProcess* memory_;
  static int memory_port_;
  static std::string work_;
  static int runs_;
};
PredictionServer* DocExamplesTest::server_ = nullptr;
ChildProcess* DocExamplesTest::memory_ = nullptr;
int DocExamplesTest::memory_port_ = 0;
std::string DocExamplesTest::work_;
int DocExamplesTest::runs_ = 0;

// A grpcurl line as the shell expands it: target, method, -H header, -d body.
struct GrpcurlCall {
  std::string target, method, header, body;
};

constexpr char kGrpcurlShim[] =
    "grpcurl() { local t= m= h= d=; while [ $# -gt 0 ]; do case \"$1\" in -d) d=\"$2\"; shift 2;; "
    "-H) h=\"$2\"; shift 2;; -*) shift;; *) if [ -z \"$t\" ]; then t=\"$1\"; else m=\"$1\"; fi; shift;; "
    "esac; "
    "done; printf '%s\\n%s\\n%s\\n%s\\n' \"$t\" \"$m\" \"$h\" \"$d\"; }\n";

GrpcurlCall Expand(const CommandResult& r) {
  GrpcurlCall c;
  std::istringstream in(r.output);
  std::getline(in, c.target);
  std::getline(in, c.method);
  std::getline(in, c.header);
  std::getline(in, c.body, '\0');
  if (!c.body.empty() && c.body.back() == '\n') c.body.pop_back();
  return c;
}

template <typename Request>
::testing::AssertionResult Parse(const std::string& body, Request* request) {
  const auto s = google::protobuf::util::JsonStringToMessage(body, request);
  if (s.ok()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "not a " << Request::descriptor()->full_name() << ": " << s.ToString() << "\n"
         << body.substr(0, 300);
}

TEST_F(DocExamplesTest, GrpcurlBodiesParseAsTheirRequestAndAreAccepted) {
  std::vector<std::string> docs = {"README.md"};
  for (const auto& e : std::filesystem::directory_iterator(std::string(LOCOMEM_SOURCE_DIR) + "/docs"))
    if (e.path().extension() == ".md") docs.push_back("docs/" + e.path().filename().string());
  std::sort(docs.begin(), docs.end());
  std::set<std::string> methods;
  int calls = 0;
  for (const std::string& doc : docs) {
    for (const CodeBlock& block : CodeBlocks(Doc(doc))) {
      for (const std::string& command : Commands(block.text)) {
        const std::string where = doc + ":" + std::to_string(block.line) + ": " + command;
        if (command.rfind("locomem memory", 0) == 0 && command.find("model show") != std::string::npos) {
          const auto r = Run(command);  // after the PutModel line above it
          ASSERT_EQ(r.exit_code, 0) << where << "\n" << r.output;
          EXPECT_NE(r.output.find("namespace:       site-a"), std::string::npos) << r.output;
          EXPECT_NE(r.output.find("fitted on 113 labelled events"), std::string::npos) << r.output;
          continue;
        }
        if (command.rfind("grpcurl", 0) != 0) continue;
        SCOPED_TRACE(where);
        const auto expanded = Run(kGrpcurlShim + command);
        ASSERT_EQ(expanded.exit_code, 0) << expanded.output;
        const GrpcurlCall call = Expand(expanded);
        ++calls;
        methods.insert(call.method);
        grpc::ClientContext ctx;
        ctx.set_deadline(DeadlineIn(60));
        // The service has a token: the examples without -H (tokenless
        // services) are sent with it.
        const std::string auth =
            call.header.empty() ? std::string("authorization: Bearer ") + kToken : call.header;
        ctx.AddMetadata("authorization", auth.substr(auth.find(':') + 2));
        const auto channel = grpc::CreateChannel(call.target, grpc::InsecureChannelCredentials());
        if (call.method == "locomem.v1.PredictionService/Predict") {
          ASSERT_EQ(call.target, server_->grpc_address());
          v1::PredictRequest request;
          ASSERT_TRUE(Parse(call.body, &request));
          EXPECT_FALSE(request.grid().empty());
          v1::PredictResult result;
          const auto s = v1::PredictionService::NewStub(channel)->Predict(&ctx, request, &result);
          ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
          EXPECT_EQ(result.session_id(), request.session_id());
          EXPECT_FALSE(result.event_id().empty());
        } else if (call.method == "locomem.v1.DecisionService/ListDecisions") {
          v1::ListDecisionsRequest request;
          ASSERT_TRUE(Parse(call.body, &request));
          v1::ListDecisionsResponse response;
          const auto s = v1::DecisionService::NewStub(channel)->ListDecisions(&ctx, request, &response);
          ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
          ASSERT_GE(response.decisions_size(), 1) << "no record of session " << request.session_id();
          for (const auto& d : response.decisions()) EXPECT_EQ(d.session_id(), request.session_id());
        } else if (call.method == "locomem.v1.MemoryService/PutModel") {
          ASSERT_EQ(call.target, LoopbackAddress(memory_port_));
          v1::PutModelRequest request;
          ASSERT_TRUE(Parse(call.body, &request));
          EXPECT_EQ(request.model().body(), kFusionJson);  // base64 in JSON, bytes once parsed
          v1::PutModelResponse response;
          const auto s = v1::MemoryService::NewStub(channel)->PutModel(&ctx, request, &response);
          ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
          EXPECT_GE(response.model().version(), 1);
          EXPECT_EQ(response.model().id().rfind("fusion-v", 0), 0u) << response.model().id();
        } else if (call.method == "locomem.v1.MemoryService/GetModel") {
          v1::GetModelRequest request;
          ASSERT_TRUE(Parse(call.body, &request));
          v1::GetModelResponse response;
          const auto s = v1::MemoryService::NewStub(channel)->GetModel(&ctx, request, &response);
          ASSERT_TRUE(s.ok()) << s.error_code() << " " << s.error_message();
          EXPECT_EQ(response.model().body(), kFusionJson);
        } else {
          ADD_FAILURE() << "a grpcurl method this test does not know: " << call.method;
        }
      }
    }
  }
  EXPECT_GE(calls, 5) << "the docs lost grpcurl examples";
  EXPECT_EQ(methods.size(), 4u);
}

// A synopsis as commands: optional [...] parts dropped (or all given), one
// command per alternative of `(A | B)` and of `a|b`.
std::vector<std::string> Synopsis(const std::string& line, bool with_optional = false) {
  std::string s;
  int depth = 0;
  for (char c : line) {
    if (c == '[') ++depth;
    if (depth == 0 || (with_optional && c != '[' && c != ']')) s += c;
    if (c == ']') --depth;
  }
  if (const auto open = s.find('('); open != std::string::npos) {
    const auto close = s.find(')', open);
    std::vector<std::string> out;
    std::istringstream alts(s.substr(open + 1, close - open - 1));
    std::string alt;
    while (std::getline(alts, alt, '|'))
      for (auto& c : Synopsis(s.substr(0, open) + alt + s.substr(close + 1))) out.push_back(c);
    return out;
  }
  std::istringstream words(s);
  std::string word, before;
  while (words >> word) {
    if (const auto bar = word.find('|'); bar != std::string::npos) {
      std::string after, rest;
      std::getline(words, rest);
      std::vector<std::string> out;
      std::istringstream alts(word);
      while (std::getline(alts, after, '|'))
        for (auto& c : Synopsis(before + after + rest)) out.push_back(c);
      return out;
    }
    before += word + " ";
  }
  return {before.substr(0, before.size() - 1)};
}

TEST_F(DocExamplesTest, DecisionsDocCurlExamplesRunAsWritten) {
  std::vector<std::string> commands;
  for (const CodeBlock& b : CodeBlocks(Doc("docs/DECISIONS.md")))
    if (b.text.find("TOKEN=...") != std::string::npos) commands = Commands(b.text);
  ASSERT_GE(commands.size(), 5u) << "docs/DECISIONS.md lost its Examples";
  std::string next_page_token;
  int curls = 0;
  for (std::string command : commands) {
    if (command.rfind("curl", 0) != 0) continue;  // TOKEN=, grpcurl: GrpcurlBodies... above
    ++curls;
    const bool paged = command.find("page_token=AQAAAAAAAAAy...") != std::string::npos;
    if (paged) {
      ASSERT_FALSE(next_page_token.empty()) << "no next page to ask for";
      command = ReplaceAll(command, "AQAAAAAAAAAy...", next_page_token);
    }
    const auto r = Run(command);
    ASSERT_EQ(r.exit_code, 0) << command << "\n" << r.output;
    const auto j = Json(r);
    ASSERT_TRUE(j.is_object()) << command << "\n" << r.output;
    ASSERT_FALSE(j.contains("error")) << command << "\n" << r.output;
    if (command.find("/v1/decisions/evt-0001") != std::string::npos) {
      EXPECT_EQ(j["event_id"], "evt-0001") << r.output;
      EXPECT_EQ(j["session_id"], "worker-7") << r.output;
      EXPECT_EQ(j["record_sha256"].get<std::string>().size(), 64u) << r.output;
      continue;
    }
    ASSERT_TRUE(j["decisions"].is_array()) << r.output;
    for (const auto& d : j["decisions"]) {
      if (command.find("session_id=worker-7") != std::string::npos) {
        EXPECT_EQ(d["session_id"], "worker-7");
      }
      if (command.find("mode=CDwn") != std::string::npos) {
        EXPECT_EQ(d["outcome"]["needs_confirmation"], true) << d;
        EXPECT_EQ(d["outcome"]["final_mode"], "Construction Ladder Down Climbing") << d;
      }
    }
    if (command.find("mode=CDwn") != std::string::npos && !paged) {
      // The same filters a page of one: its next_page_token is what the next example passes.
      ASSERT_GE(j["decisions"].size(), 2u) << r.output;
      const auto first = Run(ReplaceAll(command, "mode=CDwn", "mode=CDwn&page_size=1"));
      next_page_token = Json(first).value("next_page_token", "");
    }
    if (paged) {
      EXPECT_GE(j["decisions"].size(), 1u) << r.output;
    }
  }
  EXPECT_EQ(curls, 4);
}

TEST_F(DocExamplesTest, CliDocExamplesRunAsWritten) {
  struct Example {
    std::string doc, command;
    bool all_options = false;
  };
  std::vector<Example> examples;
  const std::string first_image =
      std::filesystem::directory_iterator(work_ + "/walk/images")->path().stem().string();
  for (const char* doc :
       {"docs/AGENT.md", "docs/DECISIONS.md", "docs/EVALUATION.md", "docs/LOCAL_BACKEND.md"}) {
    for (const CodeBlock& b : CodeBlocks(Doc(doc))) {
      // A synopsis continues on lines that begin with an option in brackets.
      std::string text = b.text;
      for (auto pos = text.find("\n "); pos != std::string::npos; pos = text.find("\n ", pos + 1)) {
        const auto next = text.find_first_not_of(' ', pos + 1);
        if (next != std::string::npos && text[next] == '[') text.replace(pos, next - pos, " ");
      }
      for (std::string c : Commands(text)) {
        if (c.rfind("locomem ", 0) != 0) continue;
        if (c.find("--backend openai") != std::string::npos || c.find("dev34") != std::string::npos) continue;
        c = ReplaceAll(c, "<id>", first_image);
        c = ReplaceAll(c, "f2.png ... f9.png", "f2.png f3.png f4.png f5.png f6.png f7.png f8.png f9.png");
        c = ReplaceAll(c, "/var/lib/locomem/ltm.db ...",
                       "agent-ltm.db --grid grid.jpg --command \"I'm walking.\"");
        std::vector<std::string> forms = Synopsis(c);
        const std::size_t required_only = forms.size();
        // The decisions and import synopses once more with every option (the flags must exist).
        const bool full = c.find('[') != std::string::npos &&
                          (c.rfind("locomem decisions", 0) == 0 || c.find(" import ") != std::string::npos);
        if (full)
          for (auto& f : Synopsis(ReplaceAll(c, "[filters as list]", "--session S --from T --to T"), true))
            forms.push_back(f);
        for (std::size_t k = 0; k < forms.size(); ++k) {
          std::string one = forms[k];
          one = ReplaceAll(one, "EVENT_ID", "evt-0001");
          one = ReplaceAll(one, "--session S", "--session worker-7");
          one = ReplaceAll(one, "--out DIR", "--out out" + std::to_string(examples.size()));
          one = ReplaceAll(one, "--data DIR", "--data walk");
          one = ReplaceAll(one, "--folds K", "--folds 2");
          one = ReplaceAll(one, "--db PATH", "--db import.db");
          one = ReplaceAll(one, "--target HOST:PORT", "--target 127.0.0.1:50061");
          for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
                   {"--from T1", "--from 0"},
                   {"--to T2", "--to 4102444800"},
                   {"--from T", "--from 0"},
                   {"--to T", "--to 4102444800"},
                   {"--mode M", "--mode LGN"},
                   {"--limit N", "--limit 10"},
                   {"--page-token N", "--page-token 0"},
                   {"--retention-days D", "--retention-days 30"},
                   {"--max-mb M", "--max-mb 1024"},
                   {"--config FILE", "--config agent.yaml"},
                   {"--tolerance P", "--tolerance 1e-9"},
                   {"--namespace NS", "--namespace default"},
                   {"--timeout-ms MS", "--timeout-ms 30000"},
               })
            one = ReplaceAll(one, from, to);
          examples.push_back({doc, one, k >= required_only});
        }
      }
    }
  }
  // What each prints: a field of its answer, or the files it wrote.
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"locomem predict --grid", "session:     w1\nmode:        Construction Ladder Down Climbing"},
      {"locomem predict --frames", "\"eventId\""},
      {"locomem predict --db", "mode:        Level-Ground Navigation"},
      {" list", "evt-0001"},
      {" show evt-0001", "session:            worker-7"},
      {"--format jsonl", "\"event_id\":\"evt-0001\""},
      {"--format csv", "namespace,seq,event_id,session_id"},
      {" verify", "OK: "},
      {" inputs evt-0001", "/grid.jpg "},
      {" prune-inputs", "pruned 0 past the retention"},
      {" report ", ": 1 decisions; hash chain intact"},
      {" replay", " 0 different; 0 not replayed; 0 without kept inputs"},
      {"eval --data walk --folds 2", "pooled       6"},
      {"eval --data walk", "STM+LTM      6"},
      {" import ", "imported 6 labelled events"},
  };
  std::set<std::string> seen;
  int all_options = 0;
  for (const Example& e : examples) {
    SCOPED_TRACE(e.doc + ": " + e.command);
    const auto r = Run(e.command);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    if (e.all_options) {
      ++all_options;
      EXPECT_FALSE(r.output.empty());
      continue;
    }
    for (const auto& [key, text] : expected) {
      if (e.command.find(key) == std::string::npos) continue;
      seen.insert(key);
      EXPECT_NE(r.output.find(text), std::string::npos) << r.output;
      break;
    }
  }
  EXPECT_EQ(seen.size(), expected.size()) << examples.size() << " examples";
  EXPECT_TRUE(std::filesystem::exists(work_ + "/agent-ltm.db"));
  EXPECT_GE(all_options, 8);
}

}  // namespace
}  // namespace locomem::testing
