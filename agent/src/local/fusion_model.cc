#include "locomem/agent/local/fusion_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "locomem/agent/place_descriptor.h"

namespace locomem::agent::local {
namespace {

constexpr std::array<std::string_view, kFusionTermCount> kTermNames = {
    "clear_command", "contested_command", "vague_command", "frame_cues", "frame_model",
    "stm_prior",     "weak_place",        "strong_place",  "retrieved"};

std::optional<Mode> ModeFromAbbreviation(std::string_view abbr) {
  for (int i = 0; i < kModeCount; ++i) {
    if (ModeAbbreviation(ModeAt(i)) == abbr) return ModeAt(i);
  }
  return std::nullopt;
}

/// Bound on every weight and scale of a document: far above any fit, low
/// enough that the logits stay finite.
constexpr double kMaxParameter = 1000.0;
constexpr const char* kMaxText = "1000";

bool FiniteNonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

Result<double> Number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number()) {
    return InvalidArgument(where + ": '" + key + "' missing or not a number");
  }
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) return InvalidArgument(where + ": '" + key + "' is not finite");
  return v;
}

nlohmann::json ReportToJson(const FusionFitReport& r) {
  nlohmann::json per_mode = nlohmann::json::object();
  for (int i = 0; i < kModeCount; ++i) {
    const double a = r.frames_accuracy_per_mode[static_cast<std::size_t>(i)];
    per_mode[std::string(ModeAbbreviation(ModeAt(i)))] = std::isfinite(a) ? nlohmann::json(a) : nullptr;
  }
  nlohmann::json cues = nlohmann::json::array();
  for (const auto& c : r.cues) {
    cues.push_back({{"cue", c.cue}, {"fired", c.fired}, {"supported_true", c.supported_true}});
  }
  return {{"events", r.events},
          {"folds", r.folds},
          {"l2", r.l2},
          {"oof_accuracy", r.oof_accuracy},
          {"oof_log_loss", r.oof_log_loss},
          {"oof_ece", r.oof_ece},
          {"oof_brier", r.oof_brier},
          {"frames_accuracy", r.frames_accuracy},
          {"frames_accuracy_per_mode", per_mode},
          {"cues", cues}};
}

FusionFitReport ReportFromJson(const nlohmann::json& j) {
  FusionFitReport r;
  r.events = j.value("events", 0);
  r.folds = j.value("folds", 0);
  r.l2 = j.value("l2", 0.0);
  r.oof_accuracy = j.value("oof_accuracy", 0.0);
  r.oof_log_loss = j.value("oof_log_loss", 0.0);
  r.oof_ece = j.value("oof_ece", 0.0);
  r.oof_brier = j.value("oof_brier", 0.0);
  r.frames_accuracy = j.value("frames_accuracy", 0.0);
  r.frames_accuracy_per_mode.fill(std::nan(""));
  if (j.contains("frames_accuracy_per_mode") && j["frames_accuracy_per_mode"].is_object()) {
    for (int i = 0; i < kModeCount; ++i) {
      const std::string k(ModeAbbreviation(ModeAt(i)));
      const auto& pm = j["frames_accuracy_per_mode"];
      if (pm.contains(k) && pm[k].is_number())
        r.frames_accuracy_per_mode[static_cast<std::size_t>(i)] = pm[k].get<double>();
    }
  }
  if (j.contains("cues") && j["cues"].is_array()) {
    for (const auto& c : j["cues"]) {
      if (!c.is_object()) continue;
      r.cues.push_back({c.value("cue", std::string()), c.value("fired", 0), c.value("supported_true", 0)});
    }
  }
  return r;
}

}  // namespace

std::string_view FusionTermName(FusionTerm term) {
  return kTermNames[static_cast<std::size_t>(term)];
}

std::optional<FusionTerm> FusionTermFromName(std::string_view name) {
  for (int i = 0; i < kFusionTermCount; ++i) {
    if (kTermNames[static_cast<std::size_t>(i)] == name) return static_cast<FusionTerm>(i);
  }
  return std::nullopt;
}

bool IsHazardous(Mode mode) {
  return mode != Mode::kLevelGround && mode != Mode::kSittingDown && mode != Mode::kStandingUp;
}

bool FrameClassifier::empty() const {
  return std::all_of(centroids.begin(), centroids.end(), [](const auto& c) { return c.empty(); });
}

std::array<double, kModeCount> FrameDistribution(const std::array<double, kModeCount>& cosines,
                                                 double scale) {
  std::array<double, kModeCount> p;
  double best = -1e300;
  for (double c : cosines) {
    if (std::isfinite(c)) best = std::max(best, scale * c);
  }
  if (best == -1e300) {
    p.fill(1.0 / kModeCount);
    return p;
  }
  double least = 1e300;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(cosines[i])) continue;
    p[i] = std::exp(scale * cosines[i] - best);
    least = std::min(least, p[i]);
  }
  // A mode the walk never showed is as likely as the least likely one it did.
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(cosines[i])) p[i] = least;
    sum += p[i];
  }
  for (double& v : p) v /= sum;
  return p;
}

std::array<double, kModeCount> FrameClassifier::Classify(const std::vector<float>& pooled) const {
  std::array<double, kModeCount> cosines;
  cosines.fill(std::nan(""));
  if (pooled.size() == static_cast<std::size_t>(kPlaceFrameLength)) {
    for (std::size_t m = 0; m < centroids.size(); ++m) {
      const auto& c = centroids[m];
      if (c.size() != pooled.size()) continue;
      double dot = 0.0;
      for (std::size_t i = 0; i < c.size(); ++i) dot += static_cast<double>(c[i]) * pooled[i];
      cosines[m] = dot;
    }
  }
  return FrameDistribution(cosines, scale);
}

std::string FusionModel::ToJson() const {
  nlohmann::json w = nlohmann::json::object();
  for (int i = 0; i < kFusionTermCount; ++i)
    w[std::string(kTermNames[static_cast<std::size_t>(i)])] = weights[i];
  nlohmann::json j = {{"format", "locomem.fusion.v1"}, {"id", id},
                      {"description", description},    {"weights", w},
                      {"temperature", temperature},    {"conflict_slope", conflict_slope},
                      {"hazard_cost", hazard_cost},    {"source_floor", source_floor}};
  if (!frames.empty()) {
    nlohmann::json c = nlohmann::json::object();
    for (int m = 0; m < kModeCount; ++m) {
      const auto& v = frames.centroids[static_cast<std::size_t>(m)];
      if (!v.empty()) c[std::string(ModeAbbreviation(ModeAt(m)))] = v;
    }
    j["frame_classifier"] = {{"scale", frames.scale}, {"centroids", c}};
  }
  if (report) j["fit_report"] = ReportToJson(*report);
  return j.dump(1);
}

namespace {

/// The document's fields (nlohmann may throw on a field of the wrong type).
Result<FusionModel> ParseModel(const nlohmann::json& j) {
  const std::string where = "fusion model";
  if (!j.is_object() || j.value("format", std::string()) != "locomem.fusion.v1") {
    return InvalidArgument(where + ": not a locomem.fusion.v1 document");
  }
  FusionModel m;
  m.id = j.value("id", std::string());
  m.description = j.value("description", std::string());
  if (!j.contains("weights") || !j["weights"].is_object())
    return InvalidArgument(where + ": 'weights' missing");
  for (int i = 0; i < kFusionTermCount; ++i) {
    const std::string key(kTermNames[static_cast<std::size_t>(i)]);
    LOCOMEM_ASSIGN_OR_RETURN(const double w, Number(j["weights"], key.c_str(), where + " weights"));
    if (!FiniteNonNegative(w)) return InvalidArgument(where + ": weight '" + key + "' is negative");
    if (w > kMaxParameter) return InvalidArgument(where + ": weight '" + key + "' is above " + kMaxText);
    m.weights[static_cast<std::size_t>(i)] = w;
  }
  for (const auto& [key, _] : j["weights"].items()) {
    if (!FusionTermFromName(key)) return InvalidArgument(where + ": unknown weight '" + key + "'");
  }
  LOCOMEM_ASSIGN_OR_RETURN(m.temperature, Number(j, "temperature", where));
  LOCOMEM_ASSIGN_OR_RETURN(m.conflict_slope, Number(j, "conflict_slope", where));
  LOCOMEM_ASSIGN_OR_RETURN(m.hazard_cost, Number(j, "hazard_cost", where));
  LOCOMEM_ASSIGN_OR_RETURN(m.source_floor, Number(j, "source_floor", where));
  if (!(m.temperature >= 1e-3 && m.temperature <= kMaxParameter)) {
    return InvalidArgument(where + ": 'temperature' must be in [0.001, " + kMaxText + "]");
  }
  if (!(m.conflict_slope >= 0.0 && m.conflict_slope <= kMaxParameter)) {
    return InvalidArgument(where + ": 'conflict_slope' must be in [0, " + kMaxText + "]");
  }
  if (!(m.hazard_cost >= 1.0 && m.hazard_cost <= kMaxParameter)) {
    return InvalidArgument(where + ": 'hazard_cost' must be in [1, " + kMaxText + "]");
  }
  if (!(m.source_floor > 0.0 && m.source_floor < 1.0)) {
    return InvalidArgument(where + ": 'source_floor' must be in (0, 1)");
  }
  if (j.contains("frame_classifier")) {
    const auto& fc = j["frame_classifier"];
    LOCOMEM_ASSIGN_OR_RETURN(m.frames.scale, Number(fc, "scale", where + " frame_classifier"));
    if (!(m.frames.scale >= 0.0 && m.frames.scale <= kMaxParameter)) {
      return InvalidArgument(where + ": frame_classifier 'scale' must be in [0, " + kMaxText + "]");
    }
    if (!fc.contains("centroids") || !fc["centroids"].is_object()) {
      return InvalidArgument(where + ": frame_classifier has no 'centroids'");
    }
    for (const auto& [abbr, vec] : fc["centroids"].items()) {
      const auto mode = ModeFromAbbreviation(abbr);
      if (!mode) return InvalidArgument(where + ": frame_classifier centroid of unknown mode '" + abbr + "'");
      if (!vec.is_array() || vec.size() != static_cast<std::size_t>(kPlaceFrameLength)) {
        return InvalidArgument(where + ": centroid '" + abbr + "' must hold " +
                               std::to_string(kPlaceFrameLength) + " numbers");
      }
      try {
        m.frames.centroids[static_cast<std::size_t>(ModeIndex(*mode))] = vec.get<std::vector<float>>();
      } catch (const std::exception&) {
        return InvalidArgument(where + ": centroid '" + abbr + "' holds a value that is not a number");
      }
    }
  }
  if (j.contains("fit_report") && j["fit_report"].is_object()) m.report = ReportFromJson(j["fit_report"]);
  return m;
}

}  // namespace

Result<FusionModel> FusionModel::FromJson(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    return InvalidArgument(std::string("fusion model is not valid JSON: ") + e.what());
  }
  // A field of the wrong type anywhere is a bad document, not a crash.
  try {
    return ParseModel(j);
  } catch (const nlohmann::json::exception& e) {
    return InvalidArgument(std::string("fusion model: a field has the wrong type: ") + e.what());
  }
}

std::string FusionModel::Describe() const {
  std::string s = id + ":";
  char buf[64];
  for (int i = 0; i < kFusionTermCount; ++i) {
    std::snprintf(buf, sizeof buf, "%s %s %.2f", i == 0 ? "" : ",",
                  kTermNames[static_cast<std::size_t>(i)].data(), weights[static_cast<std::size_t>(i)]);
    s += buf;
  }
  std::snprintf(buf, sizeof buf, "; T %.2f (x(1 + %.2f d)); hazard cost %.1f", temperature, conflict_slope,
                hazard_cost);
  s += buf;
  if (!frames.empty()) s += "; frame classifier";
  return s;
}

const FusionModel& ColdDefaultFusionModel() {
  // Fitted by FitFusionModel on the 113 events of the development recording
  // (no frame classifier: that would be its image data), 5 folds, l2 2,
  // prior weights 1, 2026-12-24:
  //   locomem memory fit --data $LOCOMEM_DATASET --cold --out cold.json
  // (docs/LOCAL_BACKEND.md, "Fitted fusion", has the figures of the fit).
  // Order: clear_command, contested_command, vague_command, frame_cues,
  // frame_model, stm_prior, weak_place, strong_place, retrieved.
  static const FusionModel kModel = [] {
    FusionModel m;
    m.id = "cold-default-1";
    m.description = "fitted on the development recording, without a frame classifier";
    m.weights = {1.5646, 1.4308, 1.7519, 1.7056, 1.0000, 1.3284, 0.2084, 0.7920, 0.3751};
    m.temperature = 0.1119;
    m.conflict_slope = 8.00;
    return m;
  }();
  return kModel;
}

}  // namespace locomem::agent::local
