// Planning a plausible walk: which activity follows which, when, and what
// the worker says.
#include <cmath>
#include <cstdio>
#include <random>

#include "locomem/synth/synth.h"
#include "phrasing.h"

namespace locomem::synth {
namespace {

// Activities are short runs of modes that follow each other on a site; level
// ground is walked between them.
const std::vector<std::vector<Mode>>& Activities() {
  static const std::vector<std::vector<Mode>> kActivities = {
      {Mode::kVerticalLadderUp, Mode::kVerticalLadderDown},
      {Mode::kConstructionLadderUp, Mode::kConstructionLadderDown},
      {Mode::kStairAscension},
      {Mode::kStairDescension},
      {Mode::kLowSpace},
      {Mode::kLowSpace, Mode::kLowSpace},
      {Mode::kSittingDown, Mode::kStandingUp},
      {Mode::kSteppingOverBox},
      {Mode::kSteppingOverPipe},
  };
  return kActivities;
}

std::string MakeId(std::mt19937_64& rng) {
  const std::uint64_t a = rng();
  const std::uint64_t b = rng();
  char buf[40];
  // uuid v4 layout (version nibble 4, variant 10xx).
  std::snprintf(buf, sizeof buf, "%08x-%04x-4%03x-%04x-%012llx", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xfff),
                static_cast<unsigned>(0x8000 | ((b >> 48) & 0x3fff)),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return buf;
}

}  // namespace

std::string FormatTimestamp(double seconds) {
  const auto total_ms = static_cast<long long>(std::llround(std::max(seconds, 0.0) * 1000.0));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02lld:%02lld:%02lld.%03lld", total_ms / 3600000, (total_ms / 60000) % 60,
                (total_ms / 1000) % 60, total_ms % 1000);
  return buf;
}

Result<std::vector<SynthEvent>> PlanWalk(const WalkOptions& options) {
  if (options.events < 1 || options.events > 100000) {
    return InvalidArgument("events must be in [1, 100000], got " + std::to_string(options.events));
  }
  if (!(options.start_seconds >= 0.0) || !std::isfinite(options.start_seconds)) {
    return InvalidArgument("start_seconds must be a finite non-negative number");
  }
  std::mt19937_64 rng(options.seed ^ 0x6c6f636f6d656dULL);  // "locomem"
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Mode> modes;
  modes.reserve(static_cast<std::size_t>(options.events));
  const auto& acts = Activities();
  std::uniform_int_distribution<std::size_t> pick_act(0, acts.size() - 1);
  // Walk, do an activity, walk again; 1-3 level-ground events in between.
  while (static_cast<int>(modes.size()) < options.events) {
    const int walks = 1 + static_cast<int>(unit(rng) * 2.5);
    for (int i = 0; i < walks; ++i) modes.push_back(Mode::kLevelGround);
    for (Mode m : acts[pick_act(rng)]) modes.push_back(m);
  }
  modes.resize(static_cast<std::size_t>(options.events));

  std::vector<SynthEvent> events;
  events.reserve(modes.size());
  double t = options.start_seconds;
  for (Mode mode : modes) {
    SynthEvent e;
    e.id = MakeId(rng);
    e.mode = mode;
    const double r = unit(rng);
    // Roughly the reference mix: ~70% clear, ~24% vague, ~6% safety-critical.
    if (r < 0.09 && internal::CanBeSafetyCritical(mode)) {
      e.command_type = CommandType::kSafetyCritical;
    } else if (r < 0.33) {
      e.command_type = CommandType::kVague;
    } else {
      e.command_type = CommandType::kClear;
    }
    e.command = internal::PickCommand(mode, e.command_type, rng);
    e.start = std::round(t * 1000.0) / 1000.0;
    e.end = std::round((t + 0.6 + 1.4 * unit(rng)) * 1000.0) / 1000.0;
    e.render_seed = rng();
    events.push_back(std::move(e));
    t += 4.0 + 12.0 * unit(rng);  // several events fall inside the 45 s STM window
  }
  return events;
}

}  // namespace locomem::synth
