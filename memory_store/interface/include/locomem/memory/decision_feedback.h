// Feedback on an answer, linked to its decision record (docs/DECISIONS.md):
// a worker or supervisor confirmed which mode the event really was
// (SubmitFeedback). The LTM event is labelled as before; beside the records
// a row names the record it corrects, so a review sees the answer and its
// correction together. Feedback rows are not in the hash chain (they come
// later and may come more than once); they name the record by seq and its
// record_sha256.
#pragma once

#include <cstdint>
#include <string>

#include "locomem/modes.h"

namespace locomem::memory {

struct DecisionFeedback {
  std::string ns;
  std::string event_id;
  std::int64_t decision_seq = 0;  ///< the record corrected: the event's newest when the feedback came
  std::string decision_sha256;    ///< that record's record_sha256
  Mode confirmed_mode = Mode::kLevelGround;
  std::string principal;  ///< who sent it; empty when access control is off
  double at = 0.0;        ///< wall-clock seconds when it was stored
};

}  // namespace locomem::memory
