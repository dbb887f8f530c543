// What `locomem memory fit` and `locomem memory import` share to fit the
// fusion model: progress on stderr (the folds' scratch memory is
// memory::EmbeddedMemory::OpenScratch).
#pragma once

#include "locomem/agent/local/fusion_fit.h"

namespace locomem::cli {

/// "fit: fold 3/5" lines on stderr.
agent::local::FitProgress StderrProgress();

}  // namespace locomem::cli
