#include "bad_input_cases.h"

#include <httplib.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "locomem/synth/synth.h"
#include "prediction_test_util.h"
#include "support/ports.h"

namespace locomem::testing::bad_input {
namespace {

std::string Encode(const cv::Mat& image, const std::string& ext, std::vector<int> params = {}) {
  std::vector<unsigned char> buf;
  cv::imencode(ext, image, buf, params);
  return {buf.begin(), buf.end()};
}

void PutBe32(std::string& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<char>((v >> shift) & 0xFF));
}

// CRC-32 of PNG chunks (ISO 3309), so that the bomb is a well-formed PNG and
// is refused for its declared size, not for a checksum.
std::uint32_t Crc32(std::string_view bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (const char ch : bytes) {
    crc ^= static_cast<unsigned char>(ch);
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

void PutChunk(std::string& png, std::string_view type, std::string_view data) {
  PutBe32(png, static_cast<std::uint32_t>(data.size()));
  std::string body(type);
  body += data;
  png += body;
  PutBe32(png, Crc32(body));
}

}  // namespace

std::string ValidGridJpeg(std::uint64_t seed) {
  return SyntheticGridJpeg(Mode::kLevelGround, seed);
}

std::vector<std::string> ValidFramesPng(std::uint64_t seed) {
  return SyntheticFramesPng(Mode::kLevelGround, seed);
}

std::string CorruptJpegMarkers() {
  std::string jpeg = ValidGridJpeg();
  jpeg[2] = 0x00;  // the 0xFF that must start the segment after SOI
  return jpeg;
}

std::string CorruptJpegTables() {
  const std::string jpeg = ValidGridJpeg();
  std::string out = jpeg.substr(0, 2);  // SOI
  std::size_t pos = 2;
  while (pos + 4 <= jpeg.size()) {
    const auto marker = static_cast<unsigned char>(jpeg[pos + 1]);
    if (marker == 0xDA) break;  // start of scan: copy the rest as is
    const std::size_t len =
        (static_cast<unsigned char>(jpeg[pos + 2]) << 8) | static_cast<unsigned char>(jpeg[pos + 3]);
    // Keep every segment but the quantisation (DB) and Huffman (C4) tables.
    if (marker != 0xDB && marker != 0xC4) out += jpeg.substr(pos, 2 + len);
    pos += 2 + len;
  }
  out += jpeg.substr(pos);
  return out;
}

std::string TruncatedJpeg(double fraction) {
  const std::string jpeg = ValidGridJpeg();
  return jpeg.substr(0, static_cast<std::size_t>(static_cast<double>(jpeg.size()) * fraction));
}

std::string TruncatedPng() {
  const std::string png = Encode(synth::TileGrid(synth::RenderFrames(Mode::kLevelGround, 3)), ".png");
  return png.substr(0, png.size() / 2);
}

std::string PngBomb(std::uint32_t width, std::uint32_t height) {
  std::string png = "\x89PNG\r\n\x1a\n";
  std::string ihdr;
  PutBe32(ihdr, width);
  PutBe32(ihdr, height);
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8-bit RGB, deflate, no filter, no interlace
  PutChunk(png, "IHDR", ihdr);
  PutChunk(png, "IDAT", std::string("\x78\x9c\x03\x00\x00\x00\x00\x01", 8));  // an empty zlib stream
  PutChunk(png, "IEND", "");
  return png;
}

std::string JpegOfSize(int width, int height) {
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(90, 140, 200));
  cv::rectangle(image, {width / 4, height / 4}, {width / 2, height / 2}, cv::Scalar(20, 20, 20), -1);
  return Encode(image, ".jpg", {cv::IMWRITE_JPEG_QUALITY, 90});
}

std::string NotAnImage() {
  return "GIF89a this is not a JPEG or a PNG, whatever its name says";
}

std::string OversizedImage(std::size_t bytes) {
  std::string image = ValidGridJpeg();
  if (image.size() < bytes) image.resize(bytes, '\0');
  return image;
}

std::string InvalidUtf8Command() {
  return std::string("I'm climbing \xC3\x28 the ladder \xFF\xFE");
}

std::string DeepJsonArray(std::size_t depth) {
  return std::string(depth, '[') + std::string(depth, ']');
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t n = (static_cast<unsigned char>(bytes[i]) << 16) |
                            (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                            static_cast<unsigned char>(bytes[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += kAlphabet[(n >> s) & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t n = static_cast<unsigned char>(bytes[i]) << 16;
    if (rest == 2) n |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += rest == 2 ? kAlphabet[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void SetDeadline(grpc::ClientContext& ctx, double seconds) {
  ctx.set_deadline(DeadlineIn(seconds));
}

v1::PredictRequest ValidRequest(const std::string& session, double timestamp) {
  return MakeRequest(session, timestamp, "I'm walking forward on the slab", Mode::kLevelGround);
}

std::string ParamName(const std::string& name) {
  std::string out = name;
  std::replace_if(
      out.begin(), out.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); }, '_');
  return out;
}

void ExpectRejectedAndUnchanged(Services& services, const std::string& case_name,
                                const std::function<void()>& send_and_check) {
  std::string error;
  const std::string before = services.Snapshot(&error);
  ASSERT_FALSE(before.empty()) << error;

  send_and_check();
  if (::testing::Test::HasFatalFailure()) return;

  ASSERT_TRUE(services.StillUp()) << services.Logs();
  const std::string after = services.Snapshot(&error);
  ASSERT_FALSE(after.empty()) << error;
  EXPECT_EQ(before, after) << case_name << " changed STM/LTM";
}

// --- Services ---------------------------------------------------------------

std::unique_ptr<Services> Services::Start() {
  std::unique_ptr<Services> s(new Services());
  s->dir_ = MakeTempDir("locomem-badinput");
  if (s->dir_.empty()) {
    ADD_FAILURE() << "cannot create a temporary directory";
    return nullptr;
  }
  if (!s->StartMemory() || !s->StartPrediction() || !s->Seed()) return nullptr;
  return s;
}

Services::~Services() {
  if (prediction_) prediction_->Terminate();
  if (memory_) memory_->Terminate();
  std::error_code ec;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
}

bool Services::StartMemory() {
  for (int attempt = 0; attempt < 3; ++attempt) {
    memory_port_ = PickFreePort();
    ChildProcess::Options o;
    o.path = BinaryPath("services/memory/locomem-memory");
    o.args = {"--listen", memory_address(), "--db", dir_ + "/ltm.db"};
    o.log_file = dir_ + "/memory.log";
    std::string error;
    memory_ = ChildProcess::Start(o, &error);
    if (!memory_) {
      ADD_FAILURE() << "cannot start locomem-memory: " << error;
      return false;
    }
    const bool up = WaitUntil(
        [&] {
          return !memory_->Running() || WaitForGrpcServing(memory_address(), std::chrono::milliseconds(300));
        },
        std::chrono::seconds(90));
    if (up && memory_->Running()) {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(64 << 20);
      args.SetMaxSendMessageSize(64 << 20);
      memory_channel_ = grpc::CreateCustomChannel(memory_address(), grpc::InsecureChannelCredentials(), args);
      return true;
    }
    if (memory_->Running()) break;  // up but not serving: not a port race
  }
  ADD_FAILURE() << "locomem-memory did not become SERVING:\n" << (memory_ ? memory_->Log() : "");
  return false;
}

bool Services::StartPrediction() {
  for (int attempt = 0; attempt < 3; ++attempt) {
    grpc_port_ = PickFreePort();
    http_port_ = PickFreePort();
    ChildProcess::Options o;
    o.path = BinaryPath("services/prediction/locomem-prediction");
    o.args = {"--listen",      LoopbackAddress(grpc_port_),
              "--http-listen", LoopbackAddress(http_port_),
              "--memory",      memory_address(),
              "--workers",     "2"};
    // The cases' events are recordings timed from 0 s: no bound on their age.
    o.env = {{"LOCOMEM_MAX_EVENT_AGE_SECONDS", "0"}};
    o.log_file = dir_ + "/prediction.log";
    std::string error;
    prediction_ = ChildProcess::Start(o, &error);
    if (!prediction_) {
      ADD_FAILURE() << "cannot start locomem-prediction: " << error;
      return false;
    }
    const bool up = WaitUntil(
        [&] {
          return !prediction_->Running() ||
                 WaitForGrpcServing(prediction_address(), std::chrono::milliseconds(300));
        },
        std::chrono::seconds(90));
    if (up && prediction_->Running() && WaitForPortOpen(http_port_, std::chrono::seconds(30))) {
      grpc::ChannelArguments args;
      args.SetMaxReceiveMessageSize(64 << 20);
      args.SetMaxSendMessageSize(64 << 20);
      prediction_channel_ =
          grpc::CreateCustomChannel(prediction_address(), grpc::InsecureChannelCredentials(), args);
      return true;
    }
    if (prediction_->Running()) break;
  }
  ADD_FAILURE() << "locomem-prediction did not become ready:\n" << (prediction_ ? prediction_->Log() : "");
  return false;
}

bool Services::Seed() {
  auto stub = Prediction();
  const std::vector<std::pair<std::string, double>> events = {
      {kSeedSession, kSeedNewest - 1.0}, {kSeedSession, kSeedNewest}, {"seed-b", 20.0}};
  for (const auto& [session, t] : events) {
    grpc::ClientContext ctx;
    SetDeadline(ctx);
    v1::PredictResult res;
    const grpc::Status st = stub->Predict(&ctx, ValidRequest(session, t), &res);
    if (!st.ok()) {
      ADD_FAILURE() << "seeding prediction failed: " << st.error_message() << "\n" << Logs();
      return false;
    }
    seeded_ids_.push_back(res.event_id());
  }
  auto mem = Memory();
  grpc::ClientContext ctx;
  SetDeadline(ctx);
  v1::GetLtmStatsResponse stats;
  const grpc::Status st = mem->GetLtmStats(&ctx, v1::GetLtmStatsRequest(), &stats);
  if (!st.ok() || stats.namespaces_size() != 1 || stats.namespaces(0).events() != 3) {
    ADD_FAILURE() << "the seeded LTM is not one namespace of 3 events: " << st.error_message() << " "
                  << stats.DebugString();
    return false;
  }
  ltm_namespace_ = stats.namespaces(0).namespace_();
  grpc::ClientContext ectx;
  SetDeadline(ectx);
  v1::GetLtmEventRequest ereq;
  ereq.set_id(seeded_ids_.front());
  v1::GetLtmEventResponse event;
  if (const grpc::Status es = mem->GetLtmEvent(&ectx, ereq, &event); !es.ok()) {
    ADD_FAILURE() << "cannot read a seeded LTM event: " << es.error_message();
    return false;
  }
  text_dimension_ = event.event().text_embedding_size();
  image_dimension_ = event.event().image_embedding_size();
  if (text_dimension_ < 2 || image_dimension_ < 2) {
    ADD_FAILURE() << "seeded LTM event has no embeddings";
    return false;
  }
  return true;
}

std::string Services::prediction_address() const {
  return LoopbackAddress(grpc_port_);
}

std::string Services::memory_address() const {
  return LoopbackAddress(memory_port_);
}

std::unique_ptr<v1::PredictionService::Stub> Services::Prediction() const {
  return v1::PredictionService::NewStub(prediction_channel_);
}

std::unique_ptr<v1::MemoryService::Stub> Services::Memory() const {
  return v1::MemoryService::NewStub(memory_channel_);
}

std::string Services::Snapshot(std::string* error) const {
  auto mem = Memory();
  std::ostringstream out;
  grpc::ClientContext lctx;
  SetDeadline(lctx);
  v1::ListSessionsResponse sessions;
  if (const grpc::Status s = mem->ListSessions(&lctx, v1::ListSessionsRequest(), &sessions); !s.ok()) {
    *error = "ListSessions: " + s.error_message();
    return "";
  }
  std::vector<v1::SessionInfo> infos(sessions.sessions().begin(), sessions.sessions().end());
  std::sort(infos.begin(), infos.end(),
            [](const auto& a, const auto& b) { return a.session_id() < b.session_id(); });
  for (const auto& info : infos) {
    out << "stm " << info.session_id() << " entries=" << info.entries()
        << " newest=" << info.newest_timestamp() << "\n";
    grpc::ClientContext cctx;
    SetDeadline(cctx);
    v1::GetStmContextRequest creq;
    creq.set_session_id(info.session_id());
    v1::GetStmContextResponse context;
    if (const grpc::Status s = mem->GetStmContext(&cctx, creq, &context); !s.ok()) {
      *error = "GetStmContext: " + s.error_message();
      return "";
    }
    for (const auto& e : context.entries())
      out << "  " << e.event_id() << " t=" << e.timestamp() << " mode=" << e.mode() << "\n";
  }
  grpc::ClientContext sctx;
  SetDeadline(sctx);
  v1::GetLtmStatsResponse stats;
  if (const grpc::Status s = mem->GetLtmStats(&sctx, v1::GetLtmStatsRequest(), &stats); !s.ok()) {
    *error = "GetLtmStats: " + s.error_message();
    return "";
  }
  for (const auto& n : stats.namespaces()) {
    out << "ltm " << n.namespace_() << " events=" << n.events() << " safety=" << n.safety_critical()
        << " labelled=" << n.labelled() << " dim=" << n.dimension()
        << " mean_importance=" << n.mean_importance() << "\n";
  }
  for (const std::string& id : seeded_ids_) {
    grpc::ClientContext ectx;
    SetDeadline(ectx);
    v1::GetLtmEventRequest ereq;
    ereq.set_id(id);
    v1::GetLtmEventResponse e;
    if (const grpc::Status s = mem->GetLtmEvent(&ectx, ereq, &e); !s.ok()) {
      *error = "GetLtmEvent " + id + ": " + s.error_message();
      return "";
    }
    const auto& ev = e.event();
    out << "  " << ev.id() << " mode=" << ev.mode() << " confirmed=" << ev.confirmed_mode()
        << " importance=" << ev.importance() << " accesses=" << ev.access_count()
        << " reinforced=" << ev.last_reinforced() << "\n";
  }
  return out.str();
}

::testing::AssertionResult Services::StillUp() {
  if (!memory_->Running())
    return ::testing::AssertionFailure() << "locomem-memory exited:\n" << memory_->Log();
  if (!prediction_->Running())
    return ::testing::AssertionFailure() << "locomem-prediction exited:\n" << prediction_->Log();
  for (const std::string& address : {prediction_address(), memory_address()}) {
    const std::string health = HealthStatus(address);
    if (health != "SERVING") return ::testing::AssertionFailure() << address << " health is " << health;
  }
  httplib::Client client("127.0.0.1", http_port_);
  client.set_read_timeout(30, 0);
  const auto r = client.Get("/healthz");
  if (!r || r->status != 200) return ::testing::AssertionFailure() << "REST /healthz did not answer 200";
  return ::testing::AssertionSuccess();
}

std::string Services::Logs() const {
  std::string out;
  if (memory_) out += "--- locomem-memory log ---\n" + memory_->Log();
  if (prediction_) out += "--- locomem-prediction log ---\n" + prediction_->Log();
  // Logs can be long; the tail is what explains a failure.
  if (out.size() > 20000) out = out.substr(out.size() - 20000);
  return out;
}

}  // namespace locomem::testing::bad_input
