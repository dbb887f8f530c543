// Files that keep an HNSW graph across restarts, beside the LTM database:
//
//   <db path>.hnsw/<key>-<collection>.graph   hnswlib's saveIndex output
//   <db path>.hnsw/<key>-<collection>.meta    text: format version, namespace,
//                                             collection, dimension, M,
//                                             ef_construction, graph size and
//                                             a 64-bit checksum of the graph
//
// <key> is a hash of the namespace name (names are arbitrary strings); the
// meta file holds the name itself, which is checked on load. Both files are
// written to temporary names and renamed into place, meta last, so a crash
// leaves either the old pair, or a pair whose checksum does not match (which
// the loader rejects). The graph is derived data: losing it costs a rebuild,
// never events.
#pragma once

#include <memory>
#include <string>

#include "hnsw_index.h"
#include "locomem/status.h"

namespace locomem::memory {

/// "<db_path>.hnsw".
std::string GraphDirectory(const std::string& db_path);

/// Writes `index` for (ns, collection) into `dir` (created when missing).
Status WriteGraphFiles(const HnswIndex& index, const std::string& dir, const std::string& ns,
                       const std::string& collection);

/// Reads the graph for (ns, collection) from `dir`. NOT_FOUND when there is
/// none; FAILED_PRECONDITION when it was built for another namespace,
/// dimension or other HNSW build parameters (M, ef_construction); DATA_LOSS
/// when the meta file is malformed or the checksum does not match. The
/// message says which.
Result<std::unique_ptr<HnswIndex>> ReadGraphFiles(const std::string& dir, const std::string& ns,
                                                  const std::string& collection, int dimension,
                                                  const HnswParams& params);

}  // namespace locomem::memory
