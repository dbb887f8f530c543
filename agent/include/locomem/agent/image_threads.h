// Process-wide thread count of the image library (OpenCV) behind frame
// decoding, the local backend's frame analysis and the local image embedder.
//
// OpenCV splits an operation over its own worker pool (TBB in Debian's
// build). locomem already runs events in parallel on its own workers, and its
// images are tiny (64-px frames), so that pool mostly spins: on this project's
// 2-core reference box the local perception of one event cost 1.84 ms of its
// thread plus ~0.6 of a core spinning in the pool with OpenCV's default, and
// 1.40 ms with no spinning at 1 thread (docs/PERFORMANCE.md). Binaries call
// SetImageLibraryThreads once at start-up; 1 is the default everywhere.
#pragma once

#include "locomem/status.h"

namespace locomem::agent {

/// Sets OpenCV's thread count for the whole process: 1 = every image
/// operation runs on the calling thread (the default of locomem's binaries);
/// N > 1 = a pool of N. INVALID_ARGUMENT outside [1, 256]. It rebuilds
/// OpenCV's global pool: call it at start-up (main, service start), not
/// while image operations may run on other threads.
Status SetImageLibraryThreads(int threads);

/// OpenCV's current thread count (for logs and tests).
int ImageLibraryThreads();

}  // namespace locomem::agent
