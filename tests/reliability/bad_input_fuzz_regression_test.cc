// Regression inputs of the fuzz targets (fuzz/) and of the bad-input suites,
// replayed against the parsers in-process: each must be rejected with
// INVALID_ARGUMENT and a message naming the problem, never crash.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "locomem/agent/frames.h"
#include "locomem/agent/perception_json.h"
#include "locomem/prediction/rest_request.h"
#include "locomem/prediction/rest_values.h"

namespace locomem {
namespace {

std::string Jpeg(int w, int h) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(30, 90, 160));
  cv::circle(m, {w / 2, h / 2}, std::min(w, h) / 3, cv::Scalar(200, 200, 20), -1);
  std::vector<unsigned char> buf;
  cv::imencode(".jpg", m, buf);
  return {buf.begin(), buf.end()};
}

// Found by the bad-input suite: libjpeg decodes a cut-short JPEG with a
// warning only (grey rows), so truncation must be detected before decoding.
TEST(FramesRegression, TruncatedJpegIsRefusedAtEveryLength) {
  const std::string jpeg = Jpeg(240, 240);
  ASSERT_TRUE(agent::DecodeGrid(jpeg).ok());
  for (std::size_t n = 0; n + 2 <= jpeg.size(); n += 97) {
    const auto r = agent::DecodeGrid(std::string_view(jpeg).substr(0, n));
    ASSERT_FALSE(r.ok()) << "prefix of " << n << " bytes was accepted";
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
  }
  const auto cut = agent::DecodeGrid(std::string_view(jpeg).substr(0, jpeg.size() * 3 / 4));
  EXPECT_NE(cut.status().message().find("truncated"), std::string::npos) << cut.status().message();
}

TEST(FramesRegression, TrailingBytesAfterTheEndMarkerAreAccepted) {
  // Some cameras append data after EOI; that is not truncation.
  EXPECT_TRUE(agent::DecodeGrid(Jpeg(240, 240) + std::string(64, '\0')).ok());
}

TEST(FramesRegression, EveryPrefixOfAHeaderIsProbedSafely) {
  const std::string jpeg = Jpeg(96, 96);
  for (std::size_t n = 0; n < 700 && n < jpeg.size(); ++n) (void)agent::ProbeImage(jpeg.substr(0, n));
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(96, 96, CV_8UC1, cv::Scalar(7)), png);
  const std::string p(png.begin(), png.end());
  for (std::size_t n = 0; n < p.size(); ++n) EXPECT_FALSE(agent::ProbeImage(p.substr(0, n)).ok() && n < 24);
}

TEST(RestParsingRegression, DeepNestingIsRejectedWithoutRecursion) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const auto r = prediction::ParsePredictJson(deep, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("must be a JSON object"), std::string::npos);
  const auto f = prediction::ParseFeedbackJson(R"({"event_id":)" + deep + "}");
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("event_id: expected a string"), std::string::npos)
      << f.status().message();
}

TEST(RestParsingRegression, ParseErrorsSayWhereAndWhat) {
  const auto r = prediction::ParsePredictJson("{\"command\": \"up \xC3\x28\"}", {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not valid JSON"), std::string::npos);
  EXPECT_NE(r.status().message().find("UTF-8"), std::string::npos) << r.status().message();
  EXPECT_EQ(r.status().message().find("[json.exception"), std::string::npos) << r.status().message();
}

TEST(RestParsingRegression, FormFieldNamesAreBounded) {
  // frame<digit><any>: the index is parsed from at most two characters.
  const auto r = prediction::ParsePredictForm({{"frame9x", "a"}, {"command", "up"}}, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

TEST(PerceptionRegression, DeepNestingAndHugeNumbersAreRejected) {
  EXPECT_FALSE(agent::ParsePerceptionJson(std::string(100000, '[') + std::string(100000, ']')).ok());
  const auto r = agent::ParsePerceptionJson(
      R"({"chain_of_thought":"","locomotion_mode":"Stair Ascension","confidence":1e999,"vagueness":0,)"
      R"("discrepancy":0,"importance":0,"environment":"","primary_object":"","secondary_objects":[],)"
      R"("spatial_relationship":"","short_summary":""})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace locomem
