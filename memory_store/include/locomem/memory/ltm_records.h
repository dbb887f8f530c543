// The system of record behind an LtmStore: where events, embeddings, frame
// sets, labels, importance state and fitted models are durable.
//
// LtmStore keeps the vector indexes, the per-event metadata, the scoring,
// the group commit and the importance logic in memory, and delegates every
// durable read and write to one LtmRecords. Two implementations:
//   - SQLite (OpenSqliteRecords): one file, one process (database_lock.h);
//   - PostgreSQL (OpenPostgresRecords, postgres_records.h): a server shared by
//     several processes.
// Both assign every event a row number that is never reused; it doubles as
// the event's label in the vector indexes.
//
// Each write method returns only after its transaction committed. Thread
// safety: none; the owner (LtmStore, the migration) serialises calls.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/ltm_config.h"
#include "locomem/status.h"
#include "locomem/stored_model.h"
#include "locomem/types.h"

namespace locomem::memory {

/// One stored event as the system of record holds it.
struct RecordRow {
  std::int64_t row = 0;
  /// Every field, including the store-owned ones (importance, access count,
  /// last_reinforced, category) and the frame set; embeddings only when asked.
  LtmEvent event;
  double base_importance = 0.0;  ///< importance at event.last_reinforced
};

/// Dimensions of one namespace, fixed by its first event.
struct NamespaceRecord {
  std::string name;
  int text_dim = 0;
  int image_dim = 0;
};

/// New persisted values of one event after a reinforced retrieval.
struct AccessWrite {
  std::int64_t row = 0;
  std::int64_t access_count = 0;
  double base = 0.0;
  double last_reinforced = 0.0;
  double importance = 0.0;
};

/// One caller's share of a group commit: new events, or access updates.
struct RecordWrite {
  /// Namespaces the call may create (name -> text, image dimension).
  const std::map<std::string, std::pair<int, int>>* namespaces = nullptr;
  /// Prepared events (store-owned fields set), without embeddings.
  const std::vector<LtmEvent>* events = nullptr;
  /// The caller's events: embeddings and frame sets, same order as `events`.
  const std::vector<LtmEvent>* source = nullptr;
  /// Access updates (a reinforcing query); used when `events` is null.
  const std::vector<AccessWrite>* access = nullptr;
  /// The decision record written with `events` (which may be empty), in the
  /// same savepoint: both are stored or neither. The store sets its chain
  /// fields (seq, prev_sha256, record_sha256). Null: none.
  DecisionRecord* decision = nullptr;

  // --- filled by WriteGroup
  std::vector<std::int64_t> rows;  ///< the row of each event, once committed
  Status status;                   ///< this call's outcome (the others are unaffected)
};

/// One committed change of an event, in commit order (PostgreSQL's change log).
struct RecordChange {
  enum class Op { kUpsert = 1, kDelete = 2 };
  std::int64_t seq = 0;  ///< strictly increasing in commit order
  Op op = Op::kUpsert;
  std::int64_t row = 0;
};

class LtmRecords {
 public:
  virtual ~LtmRecords() = default;

  /// Names the database in messages ("/var/lib/locomem/ltm.db", "postgres:host=db dbname=locomem").
  virtual const std::string& name() const = 0;
  /// The SQLite file's path (HNSW graphs are persisted beside it); nullopt
  /// when there is no such file (":memory:", PostgreSQL).
  virtual std::optional<std::string> file_path() const = 0;
  virtual StoreKind kind() const = 0;
  virtual bool is_open() const = 0;
  /// Closes the connection; later calls fail with UNAVAILABLE.
  virtual Status Close() = 0;

  // --- reading
  virtual Result<std::vector<NamespaceRecord>> Namespaces() = 0;
  /// Every event (of `ns`, or all when empty) in row order. Embeddings are
  /// read only `with_embeddings`.
  virtual Status ScanEvents(const std::string& ns, bool with_embeddings,
                            const std::function<Status(RecordRow&&)>& fn) = 0;
  /// The text and image embeddings of the given rows (nullptr: every row of
  /// `ns`), in row order.
  virtual Status ScanEmbeddings(
      const std::string& ns, const std::vector<std::int64_t>* rows,
      const std::function<Status(std::int64_t, std::vector<float>&&, std::vector<float>&&)>& fn) = 0;
  /// One event with embeddings; NOT_FOUND when the row does not exist.
  virtual Result<RecordRow> ReadEvent(std::int64_t row) = 0;
  /// The given rows with embeddings, in row order; rows that do not exist are skipped.
  virtual Status ReadEvents(const std::vector<std::int64_t>& rows,
                            const std::function<Status(RecordRow&&)>& fn) = 0;

  // --- following the writes of other processes (PostgreSQL; a SQLite file
  // has one writer and logs nothing)
  /// Whether writes are logged for ChangesSince.
  virtual bool logs_changes() const { return false; }
  /// The newest change's sequence (0 when none).
  virtual Result<std::int64_t> LatestChange() { return std::int64_t{0}; }
  /// Up to `limit` changes after `seq`, in sequence order.
  virtual Result<std::vector<RecordChange>> ChangesSince(std::int64_t seq, int limit) {
    return std::vector<RecordChange>{};
  }
  /// Waits up to `timeout` on a connection of its own for a notification
  /// that changes were committed: true when notified, or when that connection
  /// had to be re-established (notifications may have been missed), false
  /// on timeout. Unlike the other methods it may run concurrently with them
  /// (from one thread at a time).
  virtual Result<bool> WaitForChanges(std::chrono::milliseconds timeout) { return false; }

  // --- writing (each committed before it returns)
  /// One transaction for the whole group, a savepoint per write: a failing
  /// write sets its own status and leaves the others. The returned status is
  /// a failure of the transaction itself (every write's status is set too).
  virtual Status WriteGroup(const std::vector<RecordWrite*>& group) = 0;
  virtual Status SetLabel(std::int64_t row, Mode confirmed_mode, LtmCategory category) = 0;
  /// Persists decayed importances and deletes pruned rows, in one transaction.
  virtual Status ApplyMaintenance(const std::vector<std::pair<std::int64_t, double>>& decayed,
                                  const std::vector<std::int64_t>& deleted) = 0;
  /// Claims the maintenance of namespace `ns` for this process: true when it
  /// may run now (the claim is held until EndMaintenance), false when another
  /// process holds the claim or ran it less than `min_interval_seconds` ago.
  /// SQLite (one process): always true.
  virtual Result<bool> BeginMaintenance(const std::string& ns, double min_interval_seconds) = 0;
  /// Releases a claim BeginMaintenance granted (best effort: a lost
  /// connection releases it too).
  virtual void EndMaintenance(const std::string& ns) = 0;

  // --- fitted models
  /// Stores the next version of (ns, kind): version and id are assigned in
  /// the transaction. `model` was validated by the caller, who set created_at.
  virtual Result<StoredModel> PutModel(const StoredModel& model) = 0;
  virtual Result<StoredModel> GetModel(const std::string& ns, ModelKind kind) = 0;
  /// Every stored version of every model, ordered by namespace, kind, version.
  virtual Result<std::vector<StoredModel>> AllModels() = 0;

  // --- copying between stores (`locomem memory migrate`)
  /// Inserts events exactly as given (every store-owned field kept; rows are
  /// assigned anew), creating their namespaces; an id already stored is
  /// skipped. One transaction. Returns how many were inserted.
  virtual Result<std::int64_t> ImportEvents(const std::vector<RecordRow>& events) = 0;
  /// Inserts a model version as given; false when that (ns, kind, version) is stored.
  virtual Result<bool> ImportModel(const StoredModel& model) = 0;
};

/// Opens (creating, migrating) the SQLite file at `path` (":memory:" for a
/// throwaway store), locked against other processes until Close().
Result<std::unique_ptr<LtmRecords>> OpenSqliteRecords(const std::string& path, const LtmConfig& config);

}  // namespace locomem::memory
