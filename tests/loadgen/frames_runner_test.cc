// Frame sources and the runner's scheduling rules (with an in-process
// driver that answers on its own thread, so no network is involved).
#include <gtest/gtest.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <thread>

#include "locomem/loadgen/frame_source.h"
#include "locomem/loadgen/runner.h"

namespace locomem::loadgen {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("locomem-loadgen-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(FrameSource, GeneratedFramesAreDecodable700x700Grids) {
  const auto items = GenerateFrames(5, 3);
  ASSERT_EQ(items.size(), 5u);
  for (const auto& item : items) {
    EXPECT_FALSE(item.command.empty());
    const std::vector<unsigned char> bytes(item.grid.begin(), item.grid.end());
    const cv::Mat grid = cv::imdecode(bytes, cv::IMREAD_COLOR);
    ASSERT_FALSE(grid.empty());
    EXPECT_EQ(grid.cols, 700);
    EXPECT_EQ(grid.rows, 700);
  }
  EXPECT_EQ(GenerateFrames(5, 3)[2].grid, items[2].grid);  // deterministic
}

TEST(FrameSource, LoadsADatasetDirectoryInOrder) {
  const fs::path dir = TempDir("dataset");
  fs::create_directories(dir / "images");
  const auto generated = GenerateFrames(2, 1);
  std::ofstream(dir / "data.json")
      << R"([{"id":"a","command":"I'm walking."},{"id":"b","command":"Up the ladder."}])";
  std::ofstream(dir / "images" / "a.jpg", std::ios::binary) << generated[0].grid;
  std::ofstream(dir / "images" / "b.jpg", std::ios::binary) << generated[1].grid;
  auto items = LoadDatasetFrames(dir);
  ASSERT_TRUE(items.ok()) << items.status().ToString();
  ASSERT_EQ(items->size(), 2u);
  EXPECT_EQ((*items)[1].command, "Up the ladder.");
  EXPECT_EQ((*items)[0].grid, generated[0].grid);
  EXPECT_EQ(LoadDatasetFrames(dir, 1)->size(), 1u);

  fs::remove(dir / "images" / "b.jpg");
  EXPECT_EQ(LoadDatasetFrames(dir).status().code(), StatusCode::kNotFound);
  std::ofstream(dir / "data.json") << R"({"not": "an array"})";
  EXPECT_EQ(LoadDatasetFrames(dir).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(LoadDatasetFrames(dir / "missing").status().code(), StatusCode::kNotFound);
  fs::remove_all(dir);
}

TEST(FrameSource, AttachesUtterancesByEventIdOrInTurn) {
  const fs::path dir = TempDir("audio");
  std::ofstream(dir / "b.wav", std::ios::binary) << "RIFF-b";
  std::ofstream(dir / "x.opus", std::ios::binary) << "OggS-x";
  std::ofstream(dir / "notes.txt") << "not an utterance";
  std::vector<FrameItem> items = {{"one", "g1", "b", {}}, {"two", "g2", "", {}}, {"three", "g3", "", {}}};
  auto n = AttachAudio(items, dir);
  ASSERT_TRUE(n.ok()) << n.status().ToString();
  EXPECT_EQ(*n, 2u);
  EXPECT_EQ(items[0].audio, "RIFF-b");  // named by its id
  EXPECT_EQ(items[1].audio, "OggS-x");  // in name order, rotating: b.wav, x.opus, b.wav
  EXPECT_EQ(items[2].audio, "RIFF-b");

  std::vector<FrameItem> one = {{"one", "g1", "", {}}, {"two", "g2", "", {}}};
  ASSERT_TRUE(AttachAudio(one, dir / "x.opus").ok());
  EXPECT_EQ(one[1].audio, "OggS-x");  // a single file is every event's

  fs::remove(dir / "b.wav");
  fs::remove(dir / "x.opus");
  EXPECT_EQ(AttachAudio(items, dir).status().code(), StatusCode::kNotFound);
  EXPECT_EQ(AttachAudio(items, dir / "missing.wav").status().code(), StatusCode::kNotFound);
  fs::remove_all(dir);
}

// Answers each event after `delay` on a worker thread and checks that a
// session never has two events in flight.
class DelayDriver final : public Driver {
 public:
  explicit DelayDriver(std::chrono::milliseconds delay) : delay_(delay), worker_([this] { Loop(); }) {}
  ~DelayDriver() override { Shutdown(); }
  std::string_view name() const override { return "delay"; }
  Status Connect(std::chrono::milliseconds) override { return Status::Ok(); }
  void Start(const EventData& e, Done done) override {
    std::lock_guard lock(mu_);
    if (!in_flight_.insert(e.session_id).second) ++overlaps_;
    if (e.timestamp < last_ts_[e.session_id]) ++reordered_;
    last_ts_[e.session_id] = e.timestamp;
    jobs_.push_back({e.session_id, std::chrono::steady_clock::now() + delay_, std::move(done)});
    cv_.notify_all();
  }
  void Shutdown() override {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  int overlaps() const { return overlaps_; }
  int reordered() const { return reordered_; }

 private:
  struct Job {
    std::string session;
    std::chrono::steady_clock::time_point at;
    Done done;
  };
  void Loop() {
    std::unique_lock lock(mu_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
      if (jobs_.empty()) return;
      Job job = std::move(jobs_.front());
      jobs_.pop_front();
      lock.unlock();
      std::this_thread::sleep_until(job.at);  // jobs are served one at a time: a single-worker server
      lock.lock();
      in_flight_.erase(job.session);
      lock.unlock();
      Outcome o;
      o.ok = true;
      o.refined = job.session.ends_with("0");
      job.done(o);
      lock.lock();
    }
  }
  std::chrono::milliseconds delay_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  std::set<std::string> in_flight_;
  std::map<std::string, double> last_ts_;
  int overlaps_ = 0;
  int reordered_ = 0;
  bool stop_ = false;
  std::thread worker_;
};

TEST(Runner, EventIdsAndTimestampsFollowTheSchedule) {
  RunOptions opts;
  opts.session_prefix = "run-";
  opts.base_timestamp = 1000.0;
  const std::vector<FrameItem> items = {{"a", "x", "", ""}, {"b", "y", "", ""}, {"c", "z", "", ""}};
  Slot slot;
  slot.session = 4;
  slot.sequence = 2;
  slot.offset_s = 12.5;
  const EventData e = EventFor(slot, opts, items);
  EXPECT_EQ(e.session_id, "run-4");
  EXPECT_EQ(e.event_id, "run-4-2");
  EXPECT_DOUBLE_EQ(e.timestamp, 1012.5);
  EXPECT_EQ(e.item, &items[0]);  // (4 + 2) mod 3
}

TEST(Runner, AnswersEverythingOneEventPerSessionInFlight) {
  DelayDriver driver(std::chrono::milliseconds(2));
  RunOptions opts;
  opts.schedule.sessions = 5;
  opts.schedule.rate_per_session = 20;  // 100 events/s
  opts.schedule.duration_s = 0.5;
  opts.schedule.warmup_s = 0.1;
  const auto items = GenerateFrames(2, 1);
  const Report r = RunLoad(opts, driver, items);
  EXPECT_EQ(r.scheduled, 60);
  EXPECT_EQ(r.sent, 60);
  EXPECT_EQ(r.completed, 60);
  EXPECT_EQ(r.ok, 60);
  EXPECT_EQ(r.unfinished, 0);
  EXPECT_TRUE(r.errors.empty());
  EXPECT_EQ(r.measured_ok, 50);
  EXPECT_EQ(r.latency.count, 50);
  EXPECT_EQ(r.refined, 12);          // session 0's events
  EXPECT_GE(r.latency.min_ms, 2.0);  // never shorter than the server's own time
  EXPECT_EQ(driver.overlaps(), 0);
  EXPECT_EQ(driver.reordered(), 0);
}

TEST(Runner, LatencyCountsFromTheDueTimeWhenTheServerFallsBehind) {
  // One session, 50 events/s offered, 40 ms per answer: the server can do 25/s,
  // so events queue up and the last ones wait far longer than 40 ms.
  DelayDriver driver(std::chrono::milliseconds(40));
  RunOptions opts;
  opts.schedule.sessions = 1;
  opts.schedule.rate_per_session = 50;
  opts.schedule.duration_s = 0.4;  // 20 events
  const auto items = GenerateFrames(1, 1);
  const Report r = RunLoad(opts, driver, items);
  EXPECT_EQ(r.ok, 20);
  // The 20th event is due at 0.38 s and answered no earlier than 20 * 40 ms = 0.8 s.
  EXPECT_GE(r.latency.max_ms, 400.0);
  EXPECT_EQ(driver.overlaps(), 0);
}

TEST(Runner, UnansweredEventsAreReportedAsUnfinished) {
  DelayDriver driver(std::chrono::milliseconds(400));
  RunOptions opts;
  opts.schedule.sessions = 1;
  opts.schedule.rate_per_session = 10;
  opts.schedule.duration_s = 0.3;  // 3 events, 1.2 s of work
  opts.drain = std::chrono::milliseconds(100);
  const auto items = GenerateFrames(1, 1);
  const Report r = RunLoad(opts, driver, items);
  EXPECT_EQ(r.scheduled, 3);
  EXPECT_GE(r.unfinished, 1);
  EXPECT_EQ(r.completed + r.unfinished, 3);
}

}  // namespace
}  // namespace locomem::loadgen
