// Shared parts of the bad-input suites (bad_input_grpc_test.cc,
// bad_input_rest_test.cc): the malformed payloads, and the services under
// test — the real locomem-memory and locomem-prediction binaries on loopback
// ports, the prediction service using the memory service remotely, so that
// the suites can read STM and LTM directly and prove that a rejected request
// changed neither.
//
// Every case of the tables is: send one malformed request, expect one code
// (gRPC) or status (REST) and a message substring that names the problem,
// then check that both services are still up and the memory snapshot is
// byte-for-byte what it was before the case.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "locomem/modes.h"
#include "locomem/v1/memory.grpc.pb.h"
#include "locomem/v1/prediction.grpc.pb.h"
#include "support/process.h"

namespace locomem::testing::bad_input {

// --- Payloads -------------------------------------------------------------

/// A valid 700x700 synthetic grid JPEG (the dataset's format; never the dataset).
std::string ValidGridJpeg(std::uint64_t seed = 1);
/// Nine valid synthetic PNG frames.
std::vector<std::string> ValidFramesPng(std::uint64_t seed = 1);
/// A JPEG whose marker structure after SOI is broken (a non-0xFF byte where a marker must be).
std::string CorruptJpegMarkers();
/// A JPEG with an intact SOI/SOF header whose quantisation and Huffman
/// tables were removed, so that libjpeg cannot decode the scan.
std::string CorruptJpegTables();
/// The first `fraction` of a valid grid JPEG (no end-of-image marker).
std::string TruncatedJpeg(double fraction = 0.4);
/// The first half of a valid PNG grid (IDAT cut short, no IEND).
std::string TruncatedPng();
/// A tiny, well-formed PNG (valid CRCs) whose IHDR declares `width` x `height`
/// RGB pixels: a decompression bomb if anything decoded it.
std::string PngBomb(std::uint32_t width, std::uint32_t height);
/// A valid JPEG of `width` x `height` pixels (e.g. too small to split into 3x3 frames).
std::string JpegOfSize(int width, int height);
/// Bytes that are neither PNG nor JPEG.
std::string NotAnImage();
/// A valid grid JPEG padded after its end-of-image marker (which decoders
/// ignore) to `bytes`: an image refused for its size alone.
std::string OversizedImage(std::size_t bytes);
/// The service's default per-image limit (frames.max_encoded_bytes, 8 MiB).
inline constexpr std::size_t kImageLimitBytes = 8u << 20;
/// A command with an invalid UTF-8 sequence in the middle.
std::string InvalidUtf8Command();
/// `depth` nested JSON arrays: "[[[...]]]" (balanced).
std::string DeepJsonArray(std::size_t depth);
/// Standard base64.
std::string Base64(std::string_view bytes);

// --- Services under test --------------------------------------------------

/// locomem-memory + locomem-prediction (--memory <memory address>), started
/// once per test binary, seeded with two sessions of predictions.
class Services {
 public:
  /// Starts both binaries and seeds them. Fails the current test and returns
  /// nullptr on error.
  static std::unique_ptr<Services> Start();
  ~Services();
  Services(const Services&) = delete;
  Services& operator=(const Services&) = delete;

  [[nodiscard]] std::string prediction_address() const;
  [[nodiscard]] std::string memory_address() const;
  [[nodiscard]] int http_port() const { return http_port_; }
  [[nodiscard]] std::unique_ptr<v1::PredictionService::Stub> Prediction() const;
  [[nodiscard]] std::unique_ptr<v1::MemoryService::Stub> Memory() const;

  /// Session seeded with two events; its newest STM timestamp is kSeedNewest.
  static constexpr const char* kSeedSession = "seed-a";
  static constexpr double kSeedNewest = 1000.0;
  /// LTM namespace of the seeded events and its embedding dimensions.
  [[nodiscard]] const std::string& ltm_namespace() const { return ltm_namespace_; }
  [[nodiscard]] int text_dimension() const { return text_dimension_; }
  [[nodiscard]] int image_dimension() const { return image_dimension_; }
  [[nodiscard]] const std::vector<std::string>& seeded_event_ids() const { return seeded_ids_; }

  /// A canonical text dump of STM (every session's entries) and LTM (the
  /// stats of every namespace and every seeded event's stored fields).
  /// Empty with *error on an RPC failure.
  std::string Snapshot(std::string* error) const;

  /// Both processes running, gRPC health SERVING on both, REST /healthz 200.
  ::testing::AssertionResult StillUp();

  /// Logs of both services (for failure messages).
  std::string Logs() const;

 private:
  Services() = default;
  bool StartMemory();
  bool StartPrediction();
  bool Seed();

  std::string dir_;
  int memory_port_ = 0;
  int grpc_port_ = 0;
  int http_port_ = 0;
  std::unique_ptr<ChildProcess> memory_;
  std::unique_ptr<ChildProcess> prediction_;
  std::shared_ptr<grpc::Channel> prediction_channel_;
  std::shared_ptr<grpc::Channel> memory_channel_;
  std::string ltm_namespace_;
  int text_dimension_ = 0;
  int image_dimension_ = 0;
  std::vector<std::string> seeded_ids_;
};

/// A client context with a generous deadline (the box is loaded).
void SetDeadline(grpc::ClientContext& ctx, double seconds = 60.0);

/// A valid PredictRequest for `session` at `timestamp` (synthetic grid).
v1::PredictRequest ValidRequest(const std::string& session, double timestamp);

/// Test-name-safe form of a case name (gtest parameter names are [A-Za-z0-9_]).
std::string ParamName(const std::string& name);

/// gtest parameter-name generator for a table of cases with a `name` member.
struct CaseName {
  template <typename Case>
  std::string operator()(const ::testing::TestParamInfo<Case>& p) const {
    return ParamName(p.param.name);
  }
};

// --- The fixture of both tables ---------------------------------------------

/// Starts the services once per test binary (they are slow to start and every
/// case must leave them as they were anyway).
template <typename Case>
class BadInputTest : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() { services_ = Services::Start(); }
  static void TearDownTestSuite() { services_.reset(); }
  void SetUp() override { ASSERT_NE(services_, nullptr); }
  static Services& services() { return *services_; }

 private:
  static inline std::unique_ptr<Services> services_;
};

/// One case: snapshots STM/LTM, runs `send_and_check` (sends the malformed
/// request and checks its answer; a fatal failure in it ends the case), then
/// checks that both services are still up and the snapshot is unchanged.
void ExpectRejectedAndUnchanged(Services& services, const std::string& case_name,
                                const std::function<void()>& send_and_check);

}  // namespace locomem::testing::bad_input
