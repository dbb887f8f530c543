// Disk faults of locomem-memory's SQLite LTM, on the real binary:
//  - disk full, simulated without root by RLIMIT_FSIZE on the child (SIGXFSZ
//    ignored, so write() fails with EFBIG like ENOSPC): writes fail with
//    RESOURCE_EXHAUSTED naming the database, the per-RPC metric counts them,
//    reads go on, and a restart without the limit has every acknowledged
//    event, with PRAGMA integrity_check = ok;
//  - database file and directory made read-only: while running the open
//    descriptors keep working (POSIX checks permissions at open), so writes
//    still succeed; a restart on the read-only files serves reads and refuses
//    writes with FAILED_PRECONDITION "... is read-only ..."; a restart after
//    the permissions are restored accepts writes again with nothing lost.
// As root, permissions are not enforced, so the service then runs as nobody.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "fault_util.h"
#include "services/prediction_test_util.h"
#include "support/ports.h"

namespace locomem::testing {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

constexpr int kDim = 768;

v1::LtmEvent MakeEvent(std::mt19937& rng, const std::string& id) {
  std::uniform_real_distribution<float> u(-1, 1);
  v1::LtmEvent e;
  e.set_id(id);
  e.set_namespace_("site");
  for (int i = 0; i < kDim; ++i) e.add_text_embedding(u(rng));
  for (int i = 0; i < kDim; ++i) e.add_image_embedding(u(rng));
  e.set_mode(v1::STAIR_ASCENSION);
  e.set_command("going up the stairs");
  e.mutable_scores()->set_importance(0.6);
  e.set_timestamp(1.0);
  return e;
}

grpc::Status Add(v1::MemoryService::Stub& stub, const v1::LtmEvent& e) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(20));
  v1::AddLtmEventRequest req;
  *req.mutable_event() = e;
  v1::AddLtmEventResponse res;
  return stub.AddLtmEvent(&ctx, req, &res);
}

std::int64_t EventCount(v1::MemoryService::Stub& stub) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(20));
  v1::GetLtmStatsRequest req;
  v1::GetLtmStatsResponse res;
  const auto s = stub.GetLtmStats(&ctx, req, &res);
  EXPECT_TRUE(s.ok()) << s.error_message();
  std::int64_t n = 0;
  for (const auto& ns : res.namespaces()) n += ns.events();
  return n;
}

bool Has(v1::MemoryService::Stub& stub, const std::string& id) {
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(20));
  v1::GetLtmEventRequest req;
  req.set_id(id);
  v1::GetLtmEventResponse res;
  return stub.GetLtmEvent(&ctx, req, &res).ok() && res.event().id() == id;
}

/// A query still answers (reads go on).
void ExpectQueryWorks(v1::MemoryService::Stub& stub, std::mt19937& rng) {
  const v1::LtmEvent probe = MakeEvent(rng, "probe");
  grpc::ClientContext ctx;
  ctx.set_deadline(DeadlineIn(20));
  v1::QueryLtmRequest q;
  q.set_namespace_("site");
  *q.mutable_text_embedding() = probe.text_embedding();
  *q.mutable_image_embedding() = probe.image_embedding();
  q.set_top_k(3);
  v1::QueryLtmResponse res;
  const auto s = stub.QueryLtm(&ctx, q, &res);
  EXPECT_TRUE(s.ok()) << s.error_message();
  EXPECT_GT(res.hits_size(), 0);
}

std::string IntegrityCheck(const std::string& db) {
  sqlite3* h = nullptr;
  if (sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    return "cannot open " + db;
  }
  std::string out;
  sqlite3_exec(
      h, "PRAGMA integrity_check",
      [](void* o, int, char** v, char**) {
        *static_cast<std::string*>(o) += v[0] ? v[0] : "";
        return 0;
      },
      &out, nullptr);
  sqlite3_close(h);
  return out;
}

/// A directory the service may write in, also when it runs as nobody.
std::string ServiceDir(const std::string& prefix) {
  const std::string dir = MakeTempDir(prefix);
  ::chmod(dir.c_str(), 0777);
  return dir;
}

/// True when a user other than the owner may run `path` (every directory on
/// the way searchable, the file executable, by "others").
bool OthersCanExecute(const fs::path& path) {
  fs::path p;
  for (const auto& part : fs::absolute(path)) {
    p /= part;
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0 || (st.st_mode & S_IXOTH) == 0) return false;
  }
  return true;
}

/// Root ignores file permissions: the service then runs as nobody. False
/// when that is needed but nobody cannot run the binary from this tree.
bool AsUnprivileged(MemoryProcessOptions& o) {
  if (::geteuid() != 0) return true;
  if (!OthersCanExecute(BinaryPath("services/memory/locomem-memory"))) return false;
  o.uid = 65534;  // nobody
  o.gid = 65534;
  return true;
}

TEST(DiskFaults, FullDiskFailsWritesWithResourceExhaustedReadsGoOnAndRestartKeepsEveryAcknowledgedEvent) {
  const std::string dir = ServiceDir("locomem-rel-full");
  const int port = PickFreePort();
  const int metrics_port = PickFreePort();
  MemoryProcessOptions o = MemoryOptions(port, dir + "/memory.db", dir + "/memory-full.log");
  o.extra_args = {"--metrics-listen", LoopbackAddress(metrics_port)};
  o.max_file_size = 2u << 20;  // 2 MiB: ~100 events of 2 x 768 floats
  auto memory = StartMemoryProcess(o);
  ASSERT_NE(memory, nullptr);
  auto stub = MemoryStub(port);
  std::mt19937 rng(7);
  std::vector<std::string> acked;
  grpc::Status failure;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = "full-" + std::to_string(i);
    failure = Add(*stub, MakeEvent(rng, id));
    if (!failure.ok()) break;
    acked.push_back(id);
  }
  ASSERT_FALSE(failure.ok()) << "1000 events fitted under the file size limit";
  ASSERT_GT(acked.size(), 10u);
  EXPECT_EQ(failure.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << failure.error_message();
  EXPECT_NE(failure.error_message().find("no space left for the LTM database"), std::string::npos)
      << failure.error_message();
  // Later writes fail the same way; reads go on and see exactly the acknowledged events.
  const auto again = Add(*stub, MakeEvent(rng, "full-again"));
  EXPECT_EQ(again.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << again.error_message();
  EXPECT_EQ(EventCount(*stub), static_cast<std::int64_t>(acked.size()));
  EXPECT_TRUE(Has(*stub, acked.front()));
  EXPECT_TRUE(Has(*stub, acked.back()));
  ExpectQueryWorks(*stub, rng);
  const std::string metrics = FetchMetrics(metrics_port);
  const auto failed =
      MetricSample(metrics, "locomem_memory_requests_total{code=\"RESOURCE_EXHAUSTED\",rpc=\"AddLtmEvent\"}");
  ASSERT_TRUE(failed.has_value()) << metrics.substr(0, 3000);
  EXPECT_GE(*failed, 2.0);

  // Restart without the limit: everything acknowledged is there, and writes work.
  memory->Terminate();
  EXPECT_EQ(IntegrityCheck(o.db), "ok");
  o.max_file_size.reset();
  o.log_file = dir + "/memory-after.log";
  memory = StartMemoryProcess(o);
  ASSERT_NE(memory, nullptr);
  stub = MemoryStub(port);
  EXPECT_EQ(EventCount(*stub), static_cast<std::int64_t>(acked.size()));
  int missing = 0;
  for (const auto& id : acked) missing += Has(*stub, id) ? 0 : 1;
  EXPECT_EQ(missing, 0);
  const auto after = Add(*stub, MakeEvent(rng, "after-restart"));
  EXPECT_TRUE(after.ok()) << after.error_message();
  memory->Terminate();
  EXPECT_EQ(IntegrityCheck(o.db), "ok");
  std::printf("[ figures ] disk full after %zu acknowledged events; %d missing after restart\n", acked.size(),
              missing);
  std::error_code ec;
  fs::remove_all(dir, ec);
}

TEST(DiskFaults, ReadOnlyDatabaseServesReadsRefusesWritesWithFailedPreconditionAndRecovers) {
  const std::string dir = ServiceDir("locomem-rel-ro");
  const int port = PickFreePort();
  MemoryProcessOptions o = MemoryOptions(port, dir + "/memory.db", dir + "/memory-rw.log");
  if (!AsUnprivileged(o)) {
    GTEST_SKIP()
        << "running as root and user nobody cannot execute " << BinaryPath("services/memory/locomem-memory")
        << " (a directory on its path is not world-searchable), so read-only files cannot be enforced";
  }
  auto memory = StartMemoryProcess(o);
  ASSERT_NE(memory, nullptr);
  auto stub = MemoryStub(port);
  std::mt19937 rng(11);
  std::vector<std::string> acked;
  auto add_some = [&](const std::string& prefix, int n) {
    for (int i = 0; i < n; ++i) {
      const std::string id = prefix + std::to_string(i);
      const auto s = Add(*stub, MakeEvent(rng, id));
      ASSERT_TRUE(s.ok()) << id << ": " << s.error_message();
      acked.push_back(id);
    }
  };
  add_some("before-", 5);

  // Read-only while running: the service's open descriptors keep working.
  auto set_mode = [&](fs::perms file_mode, fs::perms dir_mode) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      if (entry.path().filename().string().rfind("memory.db", 0) == 0)
        fs::permissions(entry.path(), file_mode);
    }
    fs::permissions(dir, dir_mode);
  };
  const auto ro_file = fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read;
  const auto ro_dir = ro_file | fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec;
  set_mode(ro_file, ro_dir);
  add_some("while-ro-", 3);
  memory->Terminate();

  // Restart on the read-only files: reads go on, writes are refused clearly.
  o.log_file = "";  // the directory is read-only now
  memory = StartMemoryProcess(o);
  ASSERT_NE(memory, nullptr);
  stub = MemoryStub(port);
  EXPECT_EQ(EventCount(*stub), static_cast<std::int64_t>(acked.size()));
  ExpectQueryWorks(*stub, rng);
  const auto refused = Add(*stub, MakeEvent(rng, "refused"));
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << refused.error_message();
  EXPECT_NE(refused.error_message().find("is read-only"), std::string::npos) << refused.error_message();
  EXPECT_FALSE(Has(*stub, "refused"));
  memory->Terminate();

  // Permissions restored: writes work again and nothing acknowledged is lost.
  set_mode(fs::perms::owner_read | fs::perms::owner_write | ro_file, fs::perms::all);
  o.log_file = dir + "/memory-restored.log";
  memory = StartMemoryProcess(o);
  ASSERT_NE(memory, nullptr);
  stub = MemoryStub(port);
  add_some("restored-", 2);
  int missing = 0;
  for (const auto& id : acked) missing += Has(*stub, id) ? 0 : 1;
  EXPECT_EQ(missing, 0);
  EXPECT_EQ(EventCount(*stub), static_cast<std::int64_t>(acked.size()));
  memory->Terminate();
  EXPECT_EQ(IntegrityCheck(o.db), "ok");
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace locomem::testing
