// The decision records of a remote locomem-memory (docs/DECISIONS.md): with
// `memory.address` HOST:PORT, locomem-prediction sends each record to the
// memory service, which stores it in the same transaction as the event's
// LTM write and extends the namespace's hash chain (it owns it), and reads
// them back from there for its REST routes and DecisionService.
//
// Thread safety: the recorder and the opener may be used concurrently; a
// DecisionLog they open is used by one thread at a time (as every DecisionLog).
#pragma once

#include <memory>

#include "locomem/memory/decision.h"
#include "locomem/service/remote_memory.h"

namespace locomem::service {

/// Records through `memory`: AddLtmEvent with the record, or AddDecision for a
/// record alone. The chain fields come back from the memory service.
std::shared_ptr<memory::DecisionRecorder> MakeRemoteDecisionRecorder(std::shared_ptr<RemoteMemory> memory);

/// Readers of the records `memory` stores (its decision RPCs). Namespaces,
/// Verify and Model are UNIMPLEMENTED over the API: `locomem decisions
/// --db/--postgres` verifies the memory service's store itself.
memory::DecisionLogOpener RemoteDecisionLogOpener(std::shared_ptr<RemoteMemory> memory);

}  // namespace locomem::service
