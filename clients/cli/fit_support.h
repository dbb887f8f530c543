// What `locomem memory fit` and `locomem memory import` share to fit the
// fusion model: the folds' scratch memory and progress on stderr.
#pragma once

#include "locomem/agent/local/fusion_fit.h"

namespace locomem::cli {

/// A fresh in-memory SQLite store per fold.
agent::local::ScratchMemoryFactory InMemoryScratch();

/// "fit: fold 3/5" lines on stderr.
agent::local::FitProgress StderrProgress();

}  // namespace locomem::cli
