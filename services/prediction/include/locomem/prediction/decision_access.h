// Read access to the decision records of locomem-prediction (docs/DECISIONS.md,
// "Access"): what GET /v1/decisions[/{event_id}] and the DecisionService RPCs
// answer, transport-independent.
//
// Who sees what: a caller whose role holds read_all_decisions (admin,
// auditor) sees every record of the namespaces its token may use; one that
// holds only read_own_decisions (a gateway) sees the records whose principal
// is its own name, and another's record is NOT_FOUND as if it did not exist.
// A service that keeps no records (decisions.enabled false, an
// LTM database in memory) answers UNIMPLEMENTED saying why.
//
// The records are read through readers of their own (memory::DecisionLog,
// made by the opener given to Open): the LTM file beside the store's writer
// (SQLite's WAL lets both proceed), a PostgreSQL LTM database, or the remote
// memory service that stores them. Readers are pooled: one per concurrent
// caller, up to `max_idle_readers` kept open between calls.
//
// Thread safety: every method may be called concurrently.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "locomem/memory/decision.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/modes.h"
#include "locomem/security/token_store.h"
#include "locomem/status.h"

namespace locomem::prediction {

/// A list request as the caller gave it (REST query, gRPC message), before
/// it is checked.
struct DecisionListRequest {
  std::string ns;  ///< "" = the deployment's default namespace
  std::optional<std::string> session_id;
  std::optional<double> from;  ///< capture time, seconds, inclusive
  std::optional<double> to;    ///< capture time, seconds, exclusive
  std::optional<Mode> mode;    ///< final mode
  std::optional<bool> needs_confirmation;
  std::string page_token;  ///< "" = the first page
  int page_size = 0;       ///< 0 = kDefaultPageSize
};

struct DecisionListPage {
  std::vector<memory::DecisionRecord> records;  ///< in seq order
  std::string next_page_token;                  ///< "" on the last page
};

class DecisionAccess {
 public:
  static constexpr int kDefaultPageSize = 50;
  static constexpr int kMaxPageSize = 500;

  /// Reads the records through readers `open` makes; `default_ns` is the
  /// namespace of requests that name none.
  static std::shared_ptr<DecisionAccess> Open(memory::DecisionLogOpener open, std::string default_ns,
                                              std::size_t max_idle_readers = 4);
  /// A service that keeps no records: every call is UNIMPLEMENTED with `why`.
  static std::shared_ptr<DecisionAccess> Unavailable(std::string why);
  /// False for Unavailable().
  [[nodiscard]] bool available() const { return unavailable_.empty(); }
  /// What makes the readers (null for Unavailable()): the inputs pruner opens its own.
  [[nodiscard]] const memory::DecisionLogOpener& opener() const { return open_; }

  /// The record of `event_id` (the newest when it was answered twice).
  /// `caller` null = no access control (every record). INVALID_ARGUMENT for an
  /// empty event id, PERMISSION_DENIED for a namespace outside the caller's
  /// patterns, NOT_FOUND when there is none the caller may see.
  Result<memory::DecisionRecord> Get(const security::Principal* caller, const std::string& ns,
                                     const std::string& event_id);
  /// A page of the records matching `request` that the caller may see.
  /// INVALID_ARGUMENT naming the parameter (page_size out of 0-500, from not
  /// before to, a page token of other filters), PERMISSION_DENIED as Get.
  Result<DecisionListPage> List(const security::Principal* caller, const DecisionListRequest& request);
  /// Links feedback already applied to the LTM event to the event's newest
  /// record (memory/decision_feedback.h); NOT_FOUND when it has none,
  /// UNIMPLEMENTED when the service keeps no records.
  Result<memory::DecisionFeedback> LinkFeedback(const std::string& ns, const std::string& event_id,
                                                Mode confirmed, const std::string& principal);
  /// Stores the effective configuration the service's records name, so a
  /// replay can run under it (memory::DecisionLog::PutConfig).
  Status RecordConfig(const std::string& sha256, const std::string& text);
  /// The feedback linked to an event's records, oldest first.
  Result<std::vector<memory::DecisionFeedback>> FeedbackOf(const std::string& ns,
                                                           const std::string& event_id);

 private:
  DecisionAccess(memory::DecisionLogOpener open, std::string default_ns, std::size_t max_idle,
                 std::string unavailable);

  /// What `caller` may read in `ns`: the principal to limit lists to (nullopt = all).
  Result<std::optional<std::string>> ReaderScope(const security::Principal* caller,
                                                 const std::string& ns) const;
  /// UNIMPLEMENTED (saying why) when the service keeps no records.
  [[nodiscard]] Status CheckAvailable() const;
  Result<std::unique_ptr<memory::DecisionLog>> Acquire();
  void Release(std::unique_ptr<memory::DecisionLog> log);

  const memory::DecisionLogOpener open_;
  const std::string default_ns_;
  const std::size_t max_idle_;
  const std::string unavailable_;  ///< non-empty: why no records are kept
  std::mutex mu_;
  std::vector<std::unique_ptr<memory::DecisionLog>> idle_;  // guarded by mu_
};

}  // namespace locomem::prediction
