// The inline SVG charts of the decision report (decision_report.h): the final
// mode over capture time with the guard's, the confirmation's, degradation's
// and revisions' markers, and the final probability over capture time.
// Internal to the report renderer.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "locomem/memory/decision.h"

namespace locomem::cli::report_detail {

/// The markers one decision gets.
struct DecisionFlags {
  bool replaced = false;      ///< the guard replaced the model's mode
  bool conservative = false;  ///< the guard answered the conservative mode
  bool needs_confirmation = false;
  bool degraded = false;
  bool revised = false;  ///< the cascade revised the answer later
  bool Any() const { return replaced || conservative || needs_confirmation || degraded || revised; }
};

DecisionFlags FlagsOf(const memory::DecisionRecord& r);

/// The decisions to draw, from `sorted` (by capture time): all when there are
/// at most `cap`; otherwise every flagged one (up to `cap`) and an even sample
/// of the others, still in capture-time order.
std::vector<const memory::DecisionRecord*> ChartSample(
    const std::vector<const memory::DecisionRecord*>& sorted, std::size_t cap);

/// The timeline: the 12 modes (exact names) on the y axis, capture time on x.
std::string TimelineSvg(const std::vector<const memory::DecisionRecord*>& drawn);
/// The final probability over capture time.
std::string ProbabilitySvg(const std::vector<const memory::DecisionRecord*>& drawn);

/// printf into a std::string.
std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace locomem::cli::report_detail
