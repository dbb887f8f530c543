// Charts of the eval report built from an EvalResult (private).
#pragma once

#include <string>
#include <vector>

#include "locomem/eval/result.h"

namespace locomem::eval::internal {

std::string ConditionColour(const std::string& condition);
std::string F1ByCommandTypeChart(const EvalResult& r);
/// One heat map per condition (overall).
std::vector<std::string> ConfusionHeatmaps(const EvalResult& r);
std::string ErrorRateByClassChart(const EvalResult& r);
/// For each condition, one KDE plot per score (confidence, vagueness, discrepancy).
std::vector<std::pair<std::string, std::vector<std::string>>> ScoreKdePlots(const EvalResult& r);
std::string RefinementOutcomeChart(const EvalResult& r);
std::string RefinementComparisonChart(const EvalResult& r);

}  // namespace locomem::eval::internal
