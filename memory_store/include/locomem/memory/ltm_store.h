// The durable long-term memory (docs/METHOD.md, LTM).
//
// A system of record (ltm_records.h) holds every event with its two
// embeddings, scores, importance state, access count, category, label and
// namespace: one SQLite file (WAL journal, the default) or a PostgreSQL
// database (LtmConfig::store). The vector indexes (one text and one image
// index per namespace, ExactIndex or HnswIndex by LtmConfig::index) and the
// per-event metadata live in memory and are rebuilt from the system of
// record at Open().
//
// HNSW graphs are derived data persisted beside a SQLite database (directory
// "<path>.hnsw", LtmConfig::persist_hnsw): written at Close() and after an
// Open() that had to build or repair them, read back at Open() after a
// checksum and a consistency check against the database (the graph's labels
// must be the namespace's rows and sampled vectors must equal the stored
// embeddings). A missing, corrupt or foreign graph is rebuilt from SQLite; a
// stale one (events added or deleted after it was written, e.g. after kill
// -9) is repaired by adding / removing just the difference. The database
// stays the only system of record: deleting the directory is always safe.
// Over PostgreSQL the graphs are built at every Open().
//
// Durability: Add/AddBatch return only after their transaction committed.
// SQLite: with SyncMode::kFull the WAL is fsync'ed at commit (survives kill
// -9 and power loss); with kNormal the commit is written to the WAL file but
// fsync'ed only at checkpoints, which still survives kill -9 of the process.
// PostgreSQL: the server's commit (synchronous_commit) decides.
// Group commit: concurrent Add/AddBatch calls are written together, one
// transaction (one fsync) for everything that queued while the previous
// commit was in flight; each call keeps its all-or-nothing semantics (a
// savepoint per call) and returns only once its own events are committed.
// Queries are not blocked while a commit waits for the disk.
//
// Importance: the store keeps, per event, `base_importance` (importance at
// `last_reinforced`) and computes the current importance as a pure function
// DecayedImportance(base, last_reinforced, t). Maintenance persists the
// current value (for stats) and prunes, but never moves `base` or
// `last_reinforced`, so running it twice at the same instant changes nothing.
// Only a boosted retrieval (reinforcement) rebases: base = boosted current,
// last_reinforced = query time.
//
// Fields of an added event that the store owns and ignores on input:
// importance (initially scores.importance), last_reinforced (initially the
// event's timestamp), access_count (0) and category (derived from the mode,
// or from the confirmed mode once labelled). An empty namespace means
// "default". An empty id is replaced by a generated one.
//
// Fitted models (PutModel/GetModel) live in their own table beside the
// events, every version kept; they are read from the database on each Get.
//
// Several stores over one PostgreSQL database follow each other's writes:
// every write is numbered in PostgreSQL's change log (commit order) and
// NOTIFYs; a follower thread per store waits for notifications on a
// connection of its own and applies every change after the last one it
// applied (CatchUp), also after a reconnect and at least every 250 ms, so a
// missed notification delays a change but cannot lose it.
//
// Thread safety: all methods may be called concurrently. Searches share a
// reader lock; writes take it exclusively; the database connection has its
// own mutex.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <shared_mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "locomem/memory/frame_codes.h"
#include "locomem/memory/ltm_config.h"
#include "locomem/memory/ltm_records.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/memory/vector_index.h"
#include "locomem/status.h"
#include "locomem/types.h"

namespace locomem::memory {

/// Namespace used when an event or query names none.
inline constexpr const char* kDefaultNamespace = "default";

class LtmStore {
 public:
  /// Opens or creates the store: the SQLite file at `path` (":memory:" for a
  /// throwaway store), or, when config.store is kPostgres, the PostgreSQL
  /// database of config.postgres (`path` unused).
  /// FAILED_PRECONDITION for an unknown schema version or a foreign database,
  /// INVALID_ARGUMENT for an invalid config, DATA_LOSS for a corrupt file;
  /// FAILED_PRECONDITION naming the holder when another process (or store)
  /// has the SQLite file open (database_lock.h), until this store's Close();
  /// UNAVAILABLE when PostgreSQL cannot be reached.
  static Result<std::unique_ptr<LtmStore>> Open(const std::string& path, LtmConfig config = {});
  /// The store over an opened system of record (config.store is not consulted).
  static Result<std::unique_ptr<LtmStore>> Open(std::unique_ptr<LtmRecords> records, LtmConfig config);
  ~LtmStore();
  LtmStore(const LtmStore&) = delete;
  LtmStore& operator=(const LtmStore&) = delete;

  /// Validates and stores one event; returns its id once committed.
  /// INVALID_ARGUMENT for bad scores/embeddings/mode, or an embedding whose
  /// dimension differs from the namespace's; ALREADY_EXISTS for a duplicate id.
  Result<std::string> Add(const LtmEvent& event);
  /// All events in one transaction: either all are stored or none.
  Result<std::vector<std::string>> AddBatch(const std::vector<LtmEvent>& events);

  /// Add with the event's decision record (locomem/memory/decision.h) in
  /// the same transaction: both are stored or neither. The record's
  /// namespace becomes the event's, its event_id must be the event's id; its
  /// chain fields are set once committed. FAILED_PRECONDITION when the ids
  /// differ; UNIMPLEMENTED over PostgreSQL.
  Result<std::string> AddWithDecision(const LtmEvent& event, DecisionRecord& record);
  /// A decision record alone (an event that writes nothing to LTM), through
  /// the same group commit. INVALID_ARGUMENT without an event id or with an
  /// invalid namespace (the default one when empty).
  Status AddDecision(DecisionRecord& record);

  /// docs/METHOD.md retrieval: 3k candidates from each collection, union (missing
  /// similarity = 0), blended similarity, composite ranking, top k. Hits carry
  /// the event without embeddings; `event.importance` is the current
  /// (decayed, then reinforced) importance. With query.reinforce the returned
  /// events are counted as accessed (and boosted past the 15th access), which
  /// is persisted before returning (through the group commit; memory counts
  /// the access first, so if the write fails the in-memory count is ahead of
  /// the database until the next successful write of that event or a
  /// restart). An unknown namespace yields no hits.
  Result<std::vector<LtmHit>> Query(const LtmQuery& query);

  /// Decay + prune as of `as_of` (nullopt: each namespace's newest event
  /// time, but never later than the wall clock, so that an event stamped in
  /// the future cannot age the others) for one namespace or all (empty `ns`).
  /// `decayed` counts events whose persisted importance changed.
  Result<MaintenanceReport> Maintain(std::optional<double> as_of, const std::string& ns);

  /// What a MaintainDue pass did.
  struct DueMaintenance {
    MaintenanceReport report;          ///< summed over the namespaces it ran for
    std::vector<std::string> ran;      ///< namespaces maintained by this store
    std::vector<std::string> skipped;  ///< maintained elsewhere: running now, or within the interval
  };
  /// The background pass: Maintain(nullopt, ns) for each namespace whose
  /// maintenance is due, once per namespace however many stores share the
  /// database. Over PostgreSQL each namespace is claimed first under an
  /// advisory lock (LtmRecords::BeginMaintenance): a namespace another
  /// replica is maintaining, or maintained less than `min_interval_seconds`
  /// ago, is skipped, and the others learn the outcome through the change
  /// log. Over SQLite (one process) every namespace is due.
  Result<DueMaintenance> MaintainDue(double min_interval_seconds);

  /// Per-namespace statistics (one namespace or all, sorted by name).
  /// NOT_FOUND for a named namespace that does not exist.
  Result<std::vector<NamespaceStats>> Stats(const std::string& ns) const;

  /// NOT_FOUND when no event has this id.
  Status Delete(const std::string& id);
  /// Sets the confirmed mode (and the category it implies); returns the event.
  Result<LtmEvent> Label(const std::string& id, Mode confirmed_mode);
  /// The full event including embeddings (read from the database).
  Result<LtmEvent> Get(const std::string& id) const;

  /// Stores the next version of the model's (namespace, kind) in one
  /// transaction (durable as Add is); returns it with version, id and
  /// created_at (wall clock) set. Older versions are kept. Errors as
  /// MemoryBackend::PutModel.
  Result<StoredModel> PutModel(const StoredModel& model);
  /// The newest version of (ns, kind); NOT_FOUND when none is stored.
  Result<StoredModel> GetModel(const std::string& ns, ModelKind kind) const;

  /// Applies the changes other stores committed to the database since the
  /// last catch-up (PostgreSQL; a no-op over SQLite). The follower thread
  /// calls it on every notification; callers may too.
  Status CatchUp();
  /// The change-log sequence applied so far (0 over SQLite).
  std::int64_t applied_sequence() const;
  /// Seconds since the store last found itself caught up with the change
  /// log (at open, or at the end of a successful CatchUp); nullopt over
  /// SQLite. Grows while the database is unreachable.
  std::optional<double> follow_lag_seconds() const;

  /// Names of all namespaces, sorted.
  std::vector<std::string> Namespaces() const;
  IndexKind index_kind() const { return config_.index; }
  StoreKind store_kind() const { return records_->kind(); }
  /// The database in messages and logs: the SQLite path, or "postgres:" and
  /// the DSN without its password.
  const std::string& database_name() const { return path_; }
  const LtmConfig& config() const { return config_; }

  /// How Open() obtained each HNSW graph (empty for the exact index).
  struct GraphLoad {
    std::string ns;
    std::string collection;  ///< "text" or "image"
    /// "loaded" (file used as is), "repaired" (file used, difference applied),
    /// "built" (no usable file: `reason` says why).
    std::string outcome;
    std::string reason;
    std::size_t added = 0;    ///< vectors added to the graph at Open
    std::size_t removed = 0;  ///< labels removed from the graph at Open
    double seconds = 0.0;
  };
  const std::vector<GraphLoad>& graph_loads() const { return graph_loads_; }

  /// Closes the database (checkpointing a SQLite WAL). Further calls fail with UNAVAILABLE.
  Status Close();

 private:
  struct Row {
    LtmEvent event;  // without embeddings and frame set
    double base_importance = 0.0;
    FrameCodes frames;  // the event's frame set, for set-similarity re-ranking
  };
  struct Namespace {
    int text_dim = 0;
    int image_dim = 0;
    std::unique_ptr<VectorIndex> text;
    std::unique_ptr<VectorIndex> image;
    std::unordered_set<std::int64_t> rows;
    std::optional<double> newest;
    bool graph_dirty = false;  // indexes changed since their graph files were read or written
  };
  struct WriteRequest;  // one Add/AddBatch call waiting for group commit

  LtmStore(LtmConfig config, std::unique_ptr<LtmRecords> records);
  Status LoadAll();
  Status LoadVectors(const std::string& name, Namespace& ns);
  Status LoadGraph(const std::string& name, Namespace& ns, bool text, std::vector<std::int64_t>* missing);
  Status FillIndexes(const std::string& name, Namespace& ns, const std::vector<std::int64_t>* text_rows,
                     const std::vector<std::int64_t>* image_rows);
  Status SaveGraphsLocked();
  Result<std::vector<std::string>> Enqueue(const std::vector<LtmEvent>& events, DecisionRecord* decision);
  void AwaitCommit(WriteRequest& request);
  void WriteGroup(std::vector<WriteRequest*>& group);
  void MirrorLocked(WriteRequest& request);
  void ReleasePendingLocked(const WriteRequest& request);
  Status ValidateEvent(const LtmEvent& e, std::size_t index) const;
  Namespace& EnsureNamespace(const std::string& ns, int text_dim, int image_dim);
  void RemoveRowLocked(std::int64_t row);
  void ApplyRecordLocked(RecordRow&& record);
  void Follow();
  Status CatchUpOnce();
  std::string NewIdLocked();
  Status CheckOpenLocked() const;

  std::string path_;  // the database's name in messages (records_->name())
  LtmConfig config_;
  mutable std::shared_mutex state_mu_;  // rows_, ids_, namespaces_, indexes
  mutable std::mutex db_mu_;            // records_ (one connection); taken after state_mu_
  std::unique_ptr<LtmRecords> records_;
  std::unordered_map<std::int64_t, Row> rows_;
  std::unordered_map<std::string, std::int64_t> ids_;
  std::map<std::string, Namespace> namespaces_;
  std::vector<GraphLoad> graph_loads_;  // written by Open only
  std::int64_t applied_seq_ = 0;        // under state_mu_
  // Rows whose reinforcement is applied in memory but not yet committed
  // (count of such writes, under state_mu_): CatchUp keeps their access
  // state rather than the database's older one.
  std::unordered_map<std::int64_t, int> inflight_access_;

  // Following other stores' writes (PostgreSQL).
  std::mutex catch_up_mu_;  // one CatchUp at a time; taken before state_mu_
  std::atomic<bool> stop_follow_{false};
  std::atomic<std::int64_t> caught_up_ns_{0};  // steady_clock, last time caught up
  std::thread follower_;

  // Group commit (taken after state_mu_ when both are held).
  std::mutex commit_mu_;
  std::condition_variable commit_cv_;
  std::deque<WriteRequest*> commit_queue_;
  bool commit_leader_ = false;                   // a thread is writing a group
  std::unordered_set<std::string> pending_ids_;  // ids of queued, uncommitted events
  std::map<std::string, std::pair<std::pair<int, int>, int>> pending_namespaces_;  // dims, users
  std::mt19937_64 id_rng_;                                                         // under commit_mu_
};

}  // namespace locomem::memory
