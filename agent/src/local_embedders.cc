// The weight-free deterministic embedders: hashed text n-grams and OpenCV
// image descriptors.
#include <array>
#include <opencv2/imgproc.hpp>

#include "hashing.h"
#include "locomem/agent/embedders.h"
#include "text_util.h"

namespace locomem::agent {
namespace {

bool IsWordByte(char c) {
  const auto u = static_cast<unsigned char>(c);
  return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '\'' || u >= 0x80;
}

std::vector<std::string> Words(const std::string& lower) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : lower) {
    if (IsWordByte(c)) {
      cur += c;
    } else if (!cur.empty()) {
      out.push_back(std::move(cur));
      cur.clear();
    }
  }
  if (!cur.empty()) out.push_back(std::move(cur));
  for (std::string& w : out) {
    while (!w.empty() && w.front() == '\'') w.erase(w.begin());
    while (!w.empty() && w.back() == '\'') w.pop_back();
  }
  std::erase_if(out, [](const std::string& w) { return w.empty(); });
  return out;
}

/// Function words of spoken commands: they still count, but far less.
bool IsStopword(const std::string& w) {
  static constexpr std::array<std::string_view, 40> kStop = {
      "i",    "i'm",   "im",  "am",   "is",    "are",   "be",    "a",     "an",   "the",
      "this", "that",  "to",  "of",   "on",    "in",    "at",    "it",    "it's", "and",
      "my",   "me",    "now", "just", "going", "gonna", "wanna", "want",  "will", "i'll",
      "we",   "we're", "so",  "okay", "ok",    "let",   "let's", "there", "here", "some"};
  for (std::string_view s : kStop) {
    if (w == s) return true;
  }
  return false;
}

int ClampDim(int dim) {
  return std::clamp(dim, 8, 8192);
}

// Seeds keep the three feature families apart in the hashed space.
constexpr std::uint64_t kWordSeed = 1, kBigramSeed = 2, kCharSeed = 3, kImageSeed = 4;

}  // namespace

HashedTextEmbedder::HashedTextEmbedder(int dim) : dim_(ClampDim(dim)) {}

Result<std::vector<float>> HashedTextEmbedder::Embed(std::string_view input) {
  const std::string lower = text::AsciiLower(text::Trim(input));
  if (lower.empty()) return InvalidArgument("text to embed is empty");
  std::vector<float> v(static_cast<std::size_t>(dim_), 0.0f);
  const std::vector<std::string> words = Words(lower);
  // Words carry most of the meaning (function words much less); bigrams keep
  // "climb down" apart from "down ... climb"; character n-grams inside each
  // word make inflections ("climbing", "climb") and typos land near each other.
  std::vector<double> weight(words.size());
  for (std::size_t i = 0; i < words.size(); ++i) weight[i] = IsStopword(words[i]) ? 0.25 : 1.0;
  for (std::size_t i = 0; i < words.size(); ++i) {
    hashing::AddHashed(v, hashing::Fnv1a(words[i], kWordSeed), weight[i]);
    const std::string marked = "<" + words[i] + ">";
    std::size_t grams = 0;
    for (std::size_t n = 3; n <= 5; ++n) grams += marked.size() >= n ? marked.size() - n + 1 : 0;
    if (grams == 0) continue;
    const double gram_w = 0.8 * weight[i] / std::sqrt(static_cast<double>(grams));
    for (std::size_t n = 3; n <= 5; ++n) {
      for (std::size_t k = 0; k + n <= marked.size(); ++k) {
        hashing::AddHashed(v, hashing::Fnv1a(std::string_view(marked).substr(k, n), kCharSeed), gram_w);
      }
    }
  }
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    hashing::AddHashed(v, hashing::Fnv1a(words[i] + " " + words[i + 1], kBigramSeed),
                       0.7 * std::sqrt(weight[i] * weight[i + 1]));
  }
  if (words.empty()) {
    // Only punctuation or symbols: character n-grams of the raw text.
    const std::string padded = " " + lower + " ";
    for (std::size_t n = 1; n <= 3; ++n) {
      for (std::size_t k = 0; k + n <= padded.size(); ++k) {
        hashing::AddHashed(v, hashing::Fnv1a(std::string_view(padded).substr(k, n), kCharSeed), 1.0);
      }
    }
  }
  if (!hashing::L2Normalise(v)) {
    v[hashing::Fnv1a(lower) % v.size()] = 1.0f;  // features cancelled out exactly: still a unit vector
  }
  return v;
}

ImageDescriptorEmbedder::ImageDescriptorEmbedder(int dim) : dim_(ClampDim(dim)) {}

Result<std::vector<float>> ImageDescriptorEmbedder::Embed(const Frames& frames) {
  for (int i = 0; i < kFrameCount; ++i) {
    if (frames.frames[static_cast<std::size_t>(i)].empty()) {
      return InvalidArgument("frame " + std::to_string(i + 1) + " of 9 is missing");
    }
  }
  // Native descriptor blocks, each L2-normalised then weighted, so that no
  // block dominates because of its length.
  std::vector<std::vector<float>> blocks;
  std::vector<double> weights;

  // 1. HSV colour histogram over all frames (12 hue x 4 sat x 4 value).
  {
    std::vector<float> h(12 * 4 * 4, 0.0f);
    for (const cv::Mat& f : frames.frames) {
      cv::Mat small, hsv;
      cv::resize(f, small, cv::Size(48, 48), 0, 0, cv::INTER_AREA);
      cv::cvtColor(small, hsv, cv::COLOR_BGR2HSV);
      for (int y = 0; y < hsv.rows; ++y) {
        for (int x = 0; x < hsv.cols; ++x) {
          const cv::Vec3b p = hsv.at<cv::Vec3b>(y, x);
          const int hb = std::min(11, p[0] * 12 / 180);
          const int sb = std::min(3, p[1] / 64);
          const int vb = std::min(3, p[2] / 64);
          h[static_cast<std::size_t>((hb * 4 + sb) * 4 + vb)] += 1.0f;
        }
      }
    }
    for (float& x : h) x = std::sqrt(x);  // Hellinger: tames dominant colours
    blocks.push_back(std::move(h));
    weights.push_back(1.0);
  }
  // 2. 8x8 grey thumbnail per frame, mean-centred (layout and motion).
  // 3. Gradient-orientation histogram per frame (8 bins, magnitude-weighted;
  //    rungs and steps give strong horizontal edges).
  {
    std::vector<float> thumbs, orient;
    for (const cv::Mat& f : frames.frames) {
      cv::Mat grey, thumb, small;
      cv::cvtColor(f, grey, cv::COLOR_BGR2GRAY);
      cv::resize(grey, thumb, cv::Size(8, 8), 0, 0, cv::INTER_AREA);
      const double mean = cv::mean(thumb)[0];
      for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x)
          thumbs.push_back(static_cast<float>(thumb.at<unsigned char>(y, x) - mean));
      }
      cv::resize(grey, small, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
      cv::Mat gx, gy, mag, ang;
      cv::Sobel(small, gx, CV_32F, 1, 0);
      cv::Sobel(small, gy, CV_32F, 0, 1);
      cv::cartToPolar(gx, gy, mag, ang);
      std::array<float, 8> bins{};
      for (int y = 0; y < mag.rows; ++y) {
        for (int x = 0; x < mag.cols; ++x) {
          // Orientation modulo pi: an edge and its opposite are the same edge.
          double a = ang.at<float>(y, x);
          if (a >= CV_PI) a -= CV_PI;
          const int b = std::min(7, static_cast<int>(a / CV_PI * 8.0));
          bins[static_cast<std::size_t>(b)] += mag.at<float>(y, x);
        }
      }
      orient.insert(orient.end(), bins.begin(), bins.end());
    }
    blocks.push_back(std::move(thumbs));
    weights.push_back(1.0);
    blocks.push_back(std::move(orient));
    weights.push_back(0.8);
  }

  std::vector<float> v(static_cast<std::size_t>(dim_), 0.0f);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    std::vector<float>& blk = blocks[b];
    if (!hashing::L2Normalise(blk)) continue;  // e.g. a uniform image has no gradients
    for (std::size_t i = 0; i < blk.size(); ++i) {
      const std::string key = std::to_string(b) + ":" + std::to_string(i);
      hashing::AddHashed(v, hashing::Fnv1a(key, kImageSeed), weights[b] * blk[i]);
    }
  }
  if (!hashing::L2Normalise(v)) v[0] = 1.0f;
  return v;
}

}  // namespace locomem::agent
