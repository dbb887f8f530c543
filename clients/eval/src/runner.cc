#include "locomem/eval/runner.h"

#include <chrono>
#include <cstdio>

namespace locomem::eval {

Result<RunOutput> RunEval(const Dataset& dataset, EventPredictor& predictor, const RunOptions& options) {
  RunOutput out;
  // Frames are read once and reused for every condition.
  std::vector<std::string> grids;
  grids.reserve(dataset.events.size());
  for (const auto& e : dataset.events) {
    LOCOMEM_ASSIGN_OR_RETURN(std::string bytes, ReadFileBytes(e.image_path));
    grids.push_back(std::move(bytes));
  }
  const auto stopped = [&] { return options.stop && options.stop->load(std::memory_order_relaxed); };
  for (std::size_t ci = 0; ci < options.conditions.size(); ++ci) {
    if (stopped()) {
      out.interrupted = true;
      break;
    }
    const std::string& condition = options.conditions[ci];
    LOCOMEM_RETURN_IF_ERROR(
        predictor.BeginCondition(condition).WithContext("starting condition " + condition));
    Progress progress;
    progress.label = options.label;
    progress.condition = condition;
    progress.condition_index = static_cast<int>(ci);
    progress.condition_count = static_cast<int>(options.conditions.size());
    progress.total = static_cast<int>(dataset.events.size());
    std::optional<Mode> previous_true;
    int leading_failures = 0;
    for (std::size_t i = 0; i < dataset.events.size(); ++i) {
      if (stopped()) {
        out.interrupted = true;
        break;
      }
      const DatasetEvent& e = dataset.events[i];
      EvalRecord rec;
      rec.id = e.id;
      rec.condition = condition;
      rec.timestamp = e.start;
      rec.command = e.command;
      rec.command_type = e.command_type;
      rec.true_mode = e.true_mode;
      rec.previous_true_mode = previous_true;
      const auto t0 = std::chrono::steady_clock::now();
      const Status st = predictor.Predict(e, grids[i], rec);
      rec.latency_ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (!st.ok()) {
        rec.predicted_mode.reset();
        rec.error = st.ToString();
        ++progress.errors;
        if (++leading_failures >= options.max_leading_failures && progress.done + 1 == leading_failures) {
          (void)predictor.EndCondition();
          return st.WithContext("condition " + condition + ": the first " + std::to_string(leading_failures) +
                                " events all failed; last error");
        }
      } else {
        leading_failures = 0;
        if (rec.correct()) ++progress.correct;
      }
      previous_true = e.true_mode;
      out.records.push_back(std::move(rec));
      ++progress.done;
      if (options.on_progress) options.on_progress(progress);
    }
    LOCOMEM_RETURN_IF_ERROR(predictor.EndCondition().WithContext("ending condition " + condition));
    if (out.interrupted) break;
  }
  return out;
}

std::string FormatProgress(const Progress& p, int width) {
  const double frac = p.total > 0 ? static_cast<double>(p.done) / p.total : 0.0;
  const int filled = static_cast<int>(frac * width);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(width - filled), '.');
  const int answered = p.done - p.errors;
  const std::string label = p.label.empty() ? std::string() : p.label + " ";
  char buf[200];
  std::snprintf(buf, sizeof buf, "[%s] %s%d/%d %-8s %4d/%-4d acc %.3f%s", bar.c_str(), label.c_str(),
                p.condition_index + 1, p.condition_count, p.condition.c_str(), p.done, p.total,
                answered > 0 ? static_cast<double>(p.correct) / answered : 0.0,
                p.errors > 0 ? (" errors " + std::to_string(p.errors)).c_str() : "");
  return buf;
}

}  // namespace locomem::eval
