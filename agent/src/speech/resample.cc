// Windowed-sinc resampling with a precomputed polyphase table.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "locomem/agent/speech/audio.h"

namespace locomem::agent::speech {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Zero crossings of the sinc on each side, at the output's bandwidth.
constexpr int kZeroCrossings = 16;
// Rates whose ratio needs more phases (e.g. 44100 -> 16000: 160) share a
// quantised table: 1024 phases keep the phase error below 0.05 % of a sample.
constexpr int kMaxPhases = 1024;

double Sinc(double x) {
  return x == 0.0 ? 1.0 : std::sin(kPi * x) / (kPi * x);
}

// Blackman window on [-1, 1].
double Window(double t) {
  if (t <= -1.0 || t >= 1.0) return 0.0;
  return 0.42 + 0.5 * std::cos(kPi * t) + 0.08 * std::cos(2.0 * kPi * t);
}

}  // namespace

std::vector<std::int16_t> Resample(std::span<const std::int16_t> in, int from_hz, int to_hz) {
  if (from_hz == to_hz || in.empty() || from_hz <= 0 || to_hz <= 0) return {in.begin(), in.end()};
  const int g = std::gcd(from_hz, to_hz);
  const int up = to_hz / g;  // output step in 1/up input samples
  const int phases = std::min(up, kMaxPhases);
  // Low-pass below the lower Nyquist (a little margin for the window's slope).
  const double cutoff = 0.95 * std::min(1.0, static_cast<double>(to_hz) / from_hz);
  const int half = static_cast<int>(std::ceil(kZeroCrossings / cutoff));
  const int taps = 2 * half;
  std::vector<float> table(static_cast<std::size_t>(phases) * taps);
  for (int p = 0; p < phases; ++p) {
    const double frac = static_cast<double>(p) / phases;
    double sum = 0.0;
    for (int k = 0; k < taps; ++k) {
      const double x = (k - half + 1) - frac;  // distance from the output position, input samples
      const double v = cutoff * Sinc(cutoff * x) * Window(x / half);
      table[static_cast<std::size_t>(p) * taps + k] = static_cast<float>(v);
      sum += v;
    }
    // Unit DC gain for every phase.
    for (int k = 0; k < taps; ++k) table[static_cast<std::size_t>(p) * taps + k] /= static_cast<float>(sum);
  }
  const auto n_in = static_cast<std::int64_t>(in.size());
  const auto n_out = static_cast<std::int64_t>(in.size()) * to_hz / from_hz;
  std::vector<std::int16_t> out(static_cast<std::size_t>(n_out));
  for (std::int64_t j = 0; j < n_out; ++j) {
    // Output j sits at input position j * from / to = base + frac.
    const std::int64_t num = j * from_hz;
    const std::int64_t base = num / to_hz;
    const auto phase = static_cast<int>((num % to_hz) * phases / to_hz);
    const float* coef = table.data() + static_cast<std::size_t>(phase) * taps;
    double acc = 0.0;
    const std::int64_t first = base - half + 1;
    for (int k = 0; k < taps; ++k) {
      const std::int64_t idx = first + k;
      if (idx >= 0 && idx < n_in) acc += coef[k] * in[static_cast<std::size_t>(idx)];
    }
    out[static_cast<std::size_t>(j)] =
        static_cast<std::int16_t>(std::clamp(std::lround(acc), -32768L, 32767L));
  }
  return out;
}

}  // namespace locomem::agent::speech
