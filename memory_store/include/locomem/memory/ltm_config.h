// Long-term memory configuration and the pure scoring functions of docs/METHOD.md
// (retrieval ranking, reinforcement, decay, pruning). Every weight defaults to
// the paper's value.
#pragma once

#include <cstddef>
#include <string>

#include "locomem/memory/vector_index.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::memory {

enum class SyncMode {
  /// fsync the WAL at every commit: an acknowledged add survives kill -9 and power loss.
  kFull,
  /// WAL written at commit, fsync only at checkpoints: an acknowledged add
  /// survives kill -9 of the process (the data is in the OS page cache), not
  /// necessarily a power loss or kernel crash.
  kNormal,
};

/// Which engine is the LTM's system of record (`ltm.store`, ltm_records.h).
enum class StoreKind {
  kSqlite,    ///< one SQLite file owned by one process (the default)
  kPostgres,  ///< a PostgreSQL database, `postgres.dsn` (postgres_records.h)
};

/// "sqlite" / "postgres".
const char* StoreKindName(StoreKind kind);

/// Connection to PostgreSQL (`ltm.postgres`).
struct PostgresOptions {
  /// A libpq connection string ("host=db port=5432 dbname=locomem user=locomem
  /// sslmode=verify-full sslrootcert=/etc/locomem/pg-ca.pem
  /// passfile=/run/secrets/pgpass") or URI ("postgresql://..."). Every libpq
  /// keyword is accepted, TLS and password file included. Overridden by the
  /// environment variable LOCOMEM_PG_DSN.
  std::string dsn;
  /// Seconds libpq waits for a connection (libpq's connect_timeout) when the
  /// DSN names none.
  int connect_timeout_seconds = 10;
  /// A memory service whose store has not caught up with the database's
  /// change log for longer than this reports NOT_SERVING (0: never).
  double max_lag_seconds = 5.0;
};

struct LtmConfig {
  // --- retrieval ---
  int default_top_k = 5;
  int max_top_k = 100;           ///< larger requests are INVALID_ARGUMENT
  int candidate_multiplier = 3;  ///< candidates per collection = multiplier * k
  /// With a query frame set: image-index candidates re-ranked by set
  /// similarity (the best candidates_per_collection of them are kept).
  int frame_rerank_pool = 64;
  double weight_similarity = 0.65;
  double weight_importance = 0.2;
  double weight_confidence = 0.15;
  double penalty_discrepancy = 0.3;
  double penalty_vagueness = 0.2;
  double penalty_safety_factor = 0.7;  ///< penalty multiplier for safety_critical events

  // --- reinforcement ---
  std::int64_t reinforce_after_accesses = 15;  ///< boost once access_count exceeds this
  double reinforce_factor = 1.1;
  double reinforce_safety_factor = 1.2;  ///< further factor for safety_critical
  double max_importance = 1.0;

  // --- decay (per day of capture time) and pruning ---
  double decay_rate_safety = 0.005;
  double decay_rate_routine = 0.03;
  double floor_safety = 0.3;
  double floor_routine = 0.05;
  double prune_below = 0.1;  ///< routine events under this importance are deleted

  // --- storage ---
  StoreKind store = StoreKind::kSqlite;
  PostgresOptions postgres;  ///< used when store is kPostgres
  IndexKind index = IndexKind::kExact;
  HnswParams hnsw;
  SyncMode sync = SyncMode::kFull;
  /// Keep HNSW graphs in "<db path>.hnsw/" across restarts (ltm_store.h).
  bool persist_hnsw = true;
  /// Threads for building / repairing HNSW graphs at Open (0: one per core).
  int build_threads = 0;
  int busy_timeout_ms = 5000;
};

/// Checks ranges (weights finite, rates >= 0, floors in [0,1], k limits >= 1...).
Status ValidateLtmConfig(const LtmConfig& config);

/// Category of a mode: safety_critical for CDwn, VDwn, SDsc, LSN (docs/METHOD.md).
LtmCategory CategoryOf(Mode mode);

/// Penalty of a stored event: (0.3*disc + 0.2*vague) * (0.7 if safety_critical).
double Penalty(const LtmConfig& config, const Scores& stored, LtmCategory category);

/// Similarity from the per-collection cosines with the current discrepancy d:
/// (1 - d) * text + d * image.
double BlendSimilarity(double text_similarity, double image_similarity, double discrepancy);

/// 0.65*similarity + 0.2*importance + 0.15*confidence - penalty.
double Composite(const LtmConfig& config, double similarity, double importance, double confidence,
                 double penalty);

/// Importance as of `as_of` for an event whose importance was `base` at
/// `last_reinforced`: max(floor, base * exp(-rate * days elapsed)). Elapsed time
/// is clamped at 0, so this is a pure function and never increases importance
/// above max(base, floor).
double DecayedImportance(const LtmConfig& config, LtmCategory category, double base, double last_reinforced,
                         double as_of);

/// Importance after one boosted retrieval: min(max, current * 1.1 (* 1.2 if safety_critical)).
double ReinforcedImportance(const LtmConfig& config, LtmCategory category, double current);

/// Whether an access that brings the count to `access_count_after` boosts importance.
bool ShouldReinforce(const LtmConfig& config, std::int64_t access_count_after);

/// Whether maintenance deletes an event with this current importance.
bool ShouldPrune(const LtmConfig& config, LtmCategory category, double importance);

}  // namespace locomem::memory
