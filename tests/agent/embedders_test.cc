// Local deterministic embedders, the OpenAI embeddings client, the factory.
#include "locomem/agent/embedders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "support/fake_openai_server.h"
#include "synthetic_frames.h"

namespace locomem::agent {
namespace {

using locomem::testing::FakeOpenAiServer;

double Norm(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += static_cast<double>(x) * x;
  return std::sqrt(s);
}

double Cos(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += static_cast<double>(a[i]) * b[i];
  return s;
}

TEST(HashedTextEmbedderTest, IsDeterministicNormalisedAndSized) {
  HashedTextEmbedder e(768);
  auto a = e.Embed("I'm climbing down the ladder.");
  auto b = HashedTextEmbedder(768).Embed("I'm climbing down the ladder.");
  ASSERT_TRUE(a.ok());
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_EQ(a->size(), 768u);
  EXPECT_NEAR(Norm(*a), 1.0, 1e-5);
  EXPECT_EQ(HashedTextEmbedder(64).Embed("x")->size(), 64u);
}

TEST(HashedTextEmbedderTest, SimilarCommandsAreCloserThanUnrelatedOnes) {
  HashedTextEmbedder e;
  const auto a = *e.Embed("I'm climbing down the ladder.");
  const auto b = *e.Embed("I am going to climb down this ladder");
  const auto c = *e.Embed("I'm sitting down on the bench.");
  EXPECT_GT(Cos(a, b), Cos(a, c));
  EXPECT_GT(Cos(a, *e.Embed("i'm CLIMBING down the ladder")), 0.95);  // case-insensitive
}

TEST(HashedTextEmbedderTest, RejectsEmptyTextButEmbedsPunctuation) {
  HashedTextEmbedder e;
  EXPECT_EQ(e.Embed("   ").status().code(), StatusCode::kInvalidArgument);
  auto p = e.Embed("?!");
  ASSERT_TRUE(p.ok());
  EXPECT_NEAR(Norm(*p), 1.0, 1e-5);
}

TEST(ImageDescriptorEmbedderTest, IsDeterministicAndSeparatesScenes) {
  ImageDescriptorEmbedder e(768);
  const Frames f1 = testing::SyntheticFrames(1);
  const Frames f1b = testing::SyntheticFrames(1);
  const Frames f2 = testing::SyntheticFrames(5);
  auto a = e.Embed(f1);
  auto b = e.Embed(f1b);
  auto c = e.Embed(f2);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(*a, *b);
  EXPECT_EQ(a->size(), 768u);
  EXPECT_NEAR(Norm(*a), 1.0, 1e-5);
  EXPECT_LT(Cos(*a, *c), 0.999);
  EXPECT_EQ(ImageDescriptorEmbedder(128).Embed(f1)->size(), 128u);
}

// Nine 233x233 frames of a drawn scene, shifted by `shift` px per frame.
Frames DrawnScene(bool horizontal_bars, bool brown_box, int shift) {
  Frames f;
  for (int i = 0; i < kFrameCount; ++i) {
    cv::Mat m(233, 233, CV_8UC3, cv::Scalar(90, 90, 90));
    for (int k = 0; k < 12; ++k) {
      const int p = (k * 20 + i * shift) % 233;
      if (horizontal_bars) {
        cv::rectangle(m, cv::Rect(20, p, 193, 6), cv::Scalar(200, 200, 200), cv::FILLED);
      } else {
        cv::rectangle(m, cv::Rect(p, 20, 6, 193), cv::Scalar(200, 200, 200), cv::FILLED);
      }
    }
    if (brown_box) cv::rectangle(m, cv::Rect(80, 160, 70, 55), cv::Scalar(40, 90, 150), cv::FILLED);
    f.frames[static_cast<std::size_t>(i)] = m;
  }
  return f;
}

// The place descriptor is mean-centred: the same layout seen again scores
// high, a different layout near zero (raw histograms would give both ~0.8).
TEST(ImageDescriptorEmbedderTest, SameLayoutScoresHighOtherLayoutLow) {
  ImageDescriptorEmbedder e(768);
  auto rungs = e.Embed(DrawnScene(true, false, 2));
  auto rungs_again = e.Embed(DrawnScene(true, false, 3));
  auto rails = e.Embed(DrawnScene(false, false, 2));
  ASSERT_TRUE(rungs.ok() && rungs_again.ok() && rails.ok());
  EXPECT_GT(Cos(*rungs, *rungs_again), 0.8);
  EXPECT_LT(Cos(*rungs, *rails), 0.5);
}

// A coloured object (a brown box in the lower field) makes a scene closer to
// other views with the box than to the same place without it.
TEST(ImageDescriptorEmbedderTest, ColouredObjectsCount) {
  ImageDescriptorEmbedder e(768);
  auto box = e.Embed(DrawnScene(true, true, 2));
  auto box_again = e.Embed(DrawnScene(true, true, 4));
  auto no_box = e.Embed(DrawnScene(true, false, 2));
  ASSERT_TRUE(box.ok() && box_again.ok() && no_box.ok());
  EXPECT_GT(Cos(*box, *box_again), Cos(*box, *no_box));
}

TEST(ImageDescriptorEmbedderTest, RejectsMissingFrames) {
  ImageDescriptorEmbedder e;
  EXPECT_EQ(e.Embed(Frames{}).status().code(), StatusCode::kInvalidArgument);
}

TEST(OpenAiTextEmbedderTest, PostsToEmbeddingsAndNormalises) {
  FakeOpenAiServer server;
  server.Enqueue(FakeOpenAiServer::Embeddings({{3.0f, 4.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}}),
                 locomem::testing::kEmbeddingsPath);
  OpenAiEmbedderConfig cfg;
  cfg.base_url = server.base_url();
  cfg.model = "text-embedding-test";
  cfg.api_key = "sk-embed";
  cfg.dim = 8;
  OpenAiTextEmbedder e(cfg);
  auto v = e.Embed("I'm walking");
  ASSERT_TRUE(v.ok()) << v.status().ToString();
  EXPECT_NEAR((*v)[0], 0.6, 1e-6);
  EXPECT_NEAR((*v)[1], 0.8, 1e-6);
  const auto reqs = server.requests();
  ASSERT_EQ(reqs.size(), 1u);
  EXPECT_EQ(reqs[0].path, "/v1/embeddings");
  EXPECT_EQ(reqs[0].json()["model"], "text-embedding-test");
  EXPECT_EQ(reqs[0].json()["input"], "I'm walking");
  EXPECT_EQ(reqs[0].json()["encoding_format"], "float");
  EXPECT_EQ(reqs[0].header("Authorization"), "Bearer sk-embed");
}

TEST(OpenAiTextEmbedderTest, WrongDimensionAndServerErrorsAreReported) {
  FakeOpenAiServer server;
  server.ServeEmbeddings(16);
  OpenAiEmbedderConfig cfg;
  cfg.base_url = server.base_url();
  cfg.dim = 8;
  auto v = OpenAiTextEmbedder(cfg).Embed("x");
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.status().message().find("dimension 16, configured 8"), std::string::npos);
  cfg.dim = 16;
  EXPECT_TRUE(OpenAiTextEmbedder(cfg).Embed("x").ok());

  FakeOpenAiServer failing;
  failing.SetDefault(FakeOpenAiServer::Error(503, "down"), locomem::testing::kEmbeddingsPath);
  cfg.base_url = failing.base_url();
  cfg.max_attempts = 2;
  auto f = OpenAiTextEmbedder(cfg).Embed("x");
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(failing.request_count(), 2u);
}

TEST(EmbedderFactoryTest, PicksByNameAndRejectsUnknownNames) {
  EmbedderConfig cfg;
  cfg.text_dim = 256;
  auto t = MakeTextEmbedder(cfg);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ((*t)->dimension(), 256);
  auto i = MakeImageEmbedder(cfg);
  ASSERT_TRUE(i.ok());
  EXPECT_EQ((*i)->dimension(), 768);
  cfg.text = "clip";
  EXPECT_NE(MakeTextEmbedder(cfg).status().message().find("unknown text embedder 'clip'"), std::string::npos);
  cfg.image = "clip";
  EXPECT_FALSE(MakeImageEmbedder(cfg).ok());
  EmbedderRegistry reg;
  reg.image["clip"] = [](const EmbedderConfig& c) -> Result<std::shared_ptr<ImageEmbedder>> {
    return std::shared_ptr<ImageEmbedder>(std::make_shared<ImageDescriptorEmbedder>(c.image_dim / 2));
  };
  auto r = MakeImageEmbedder(cfg, &reg);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ((*r)->dimension(), 384);
  cfg.text = "hashed";
  cfg.text_dim = 4;
  EXPECT_FALSE(MakeTextEmbedder(cfg).ok());
}

}  // namespace
}  // namespace locomem::agent
