// Copying a site's long-term memory from one system of record to another
// (`locomem memory migrate`, typically SQLite to PostgreSQL).
//
// Every event is copied exactly as stored (importance state, access count,
// label, frame set and embeddings included; the target assigns its own row
// numbers), then every version of every fitted model. An event id or model
// version the target already holds is skipped, so a second run copies
// nothing new and an interrupted run can simply be run again. Each batch is
// one transaction in the target.
//
// Verification reads both sides again and compares, per namespace, the
// number of events and a checksum: SHA-256 over the events sorted by id,
// each contributing the SHA-256 of every stored field (row numbers
// excluded). Models are compared by (namespace, kind, version) and id.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "locomem/memory/ltm_records.h"
#include "locomem/status.h"

namespace locomem::memory {

/// Count and checksum of one namespace's events.
struct NamespaceDigest {
  std::int64_t events = 0;
  std::string checksum;  ///< 64 hex digits
};

/// Per-namespace digests of everything stored in `records`, by namespace name.
Result<std::map<std::string, NamespaceDigest>> DigestEvents(LtmRecords& records);

struct NamespaceCheck {
  std::string ns;
  NamespaceDigest source;
  NamespaceDigest target;
  bool same() const { return source.events == target.events && source.checksum == target.checksum; }
};

struct MigrationReport {
  std::int64_t events_copied = 0;
  std::int64_t events_already_present = 0;
  std::int64_t models_copied = 0;
  std::int64_t models_already_present = 0;
  std::vector<NamespaceCheck> namespaces;     ///< every namespace of either side, sorted
  std::vector<std::string> model_mismatches;  ///< "ns/kind/vN: why", empty when the models agree
  /// True when every namespace is the same on both sides and the models agree.
  bool verified() const;
};

/// Progress after each batch: events handled so far of `total`.
using MigrationProgress = std::function<void(std::int64_t done, std::int64_t total)>;

/// Copies `from` into `to` (batches of `batch` events) and verifies.
/// An error stops the copy; what was committed stays (run again to finish).
Result<MigrationReport> MigrateLtm(LtmRecords& from, LtmRecords& to, const MigrationProgress& progress,
                                   std::size_t batch = 500);

}  // namespace locomem::memory
