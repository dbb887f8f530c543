#include "locomem/eval/result.h"

namespace locomem::eval {

void ComputeFigures(EvalResult& result, const TransitionAllowed& allowed) {
  result.summaries.clear();
  for (const std::string& c : result.meta.conditions) {
    bool any = false;
    for (const auto& r : result.records) {
      if (r.condition == c) {
        any = true;
        break;
      }
    }
    if (any) result.summaries.push_back(Summarize(c, result.records, allowed));
  }
  result.refinements = CompareRefinements(result.records, result.meta.conditions);
}

}  // namespace locomem::eval
