#include "locomem/types.h"

namespace locomem {

std::string_view LabelSourceName(LabelSource s) {
  switch (s) {
    case LabelSource::kPrediction:
      return "prediction";
    case LabelSource::kSelfLabelled:
      return "self_labelled";
    case LabelSource::kGuardOverride:
      return "guard_override";
  }
  return "prediction";
}

}  // namespace locomem
