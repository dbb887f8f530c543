// The weight-free deterministic embedders: hashed text n-grams and OpenCV
// image descriptors.
#include <array>
#include <opencv2/imgproc.hpp>

#include "hashing.h"
#include "locomem/agent/embedders.h"
#include "locomem/agent/place_descriptor.h"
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
  return EmbedDescribed(frames, {});
}

Result<std::vector<float>> ImageDescriptorEmbedder::EmbedDescribed(const Frames& frames,
                                                                   std::span<const float> frame_set) {
  for (int i = 0; i < kFrameCount; ++i) {
    if (frames.frames[static_cast<std::size_t>(i)].empty()) {
      return InvalidArgument("frame " + std::to_string(i + 1) + " of 9 is missing");
    }
  }
  const bool described = frame_set.size() == static_cast<std::size_t>(kFrameCount * kPlaceFrameLength);
  return FromPooled(described ? PoolFrameSet(frame_set) : PoolFrameSet(DescribeFrameSet(frames)));
}

std::vector<float> ImageDescriptorEmbedder::FromPooled(const std::vector<float>& native) const {
  std::vector<float> v(static_cast<std::size_t>(dim_), 0.0f);
  if (native.size() <= v.size()) {
    // Fits: copied as is (zero padding changes no cosine).
    std::copy(native.begin(), native.end(), v.begin());
  } else {
    // A smaller embedding: fold by signed feature hashing, which keeps inner
    // products in expectation.
    for (std::size_t i = 0; i < native.size(); ++i) {
      hashing::AddHashed(v, hashing::Fnv1a(std::to_string(i), kImageSeed), native[i]);
    }
  }
  if (!hashing::L2Normalise(v)) v[0] = 1.0f;  // e.g. uniform grey frames: still a unit vector
  return v;
}

}  // namespace locomem::agent
