// Conversions between the API messages (proto/locomem/v1/types.proto,
// memory.proto) and the domain records (common/include/locomem/types.h,
// memory_backend.h).
//
// ToProto never fails. FromProto validates what the domain requires and
// returns INVALID_ARGUMENT with a message naming the field: a mode must be one
// of the 12 (UNSPECIFIED is rejected where a mode is required). A message
// whose `scores` field is absent gets the domain defaults (importance 0.7).
#pragma once

#include <optional>

#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"
#include "locomem/stored_model.h"
#include "locomem/types.h"
#include "locomem/v1/memory.pb.h"
#include "locomem/v1/types.pb.h"

namespace locomem::service {

v1::LocomotionMode ToProto(Mode mode);
/// INVALID_ARGUMENT for UNSPECIFIED or an out-of-range value; `field` names it in the message.
Result<Mode> ModeFromProto(int mode, const char* field = "mode");
/// nullopt for UNSPECIFIED; INVALID_ARGUMENT for an out-of-range value.
Result<std::optional<Mode>> OptionalModeFromProto(int mode, const char* field);

v1::LtmCategory ToProto(LtmCategory category);

void ToProto(const Scores& in, v1::Scores* out);
Scores FromProto(const v1::Scores& in);

void ToProto(const Perception& in, v1::Perception* out);
Result<Perception> FromProto(const v1::Perception& in);

void ToProto(const StmEntry& in, v1::StmEntry* out);
Result<StmEntry> FromProto(const v1::StmEntry& in);

void ToProto(const StmContext& in, v1::GetStmContextResponse* out);
Result<StmContext> FromProto(const v1::GetStmContextResponse& in);

/// `with_embeddings` = false leaves both embeddings out (hits, listings).
void ToProto(const LtmEvent& in, v1::LtmEvent* out, bool with_embeddings = true);
Result<LtmEvent> FromProto(const v1::LtmEvent& in);

void ToProto(const LtmHit& in, v1::LtmHit* out, bool with_embeddings = false);
Result<LtmHit> FromProto(const v1::LtmHit& in);

void ToProto(const LtmQuery& in, v1::QueryLtmRequest* out);
LtmQuery FromProto(const v1::QueryLtmRequest& in);

void ToProto(const memory::SessionSummary& in, v1::SessionInfo* out);
memory::SessionSummary FromProto(const v1::SessionInfo& in);

void ToProto(const memory::NamespaceStats& in, v1::NamespaceStats* out);
memory::NamespaceStats FromProto(const v1::NamespaceStats& in);

v1::ModelKind ToProto(ModelKind kind);
/// INVALID_ARGUMENT for UNSPECIFIED or an unknown value; `field` names it in the message.
Result<ModelKind> ModelKindFromProto(int kind, const char* field = "kind");

/// `with_body` = false leaves the body out (PutModel's answer).
void ToProto(const StoredModel& in, v1::StoredModel* out, bool with_body = true);
/// INVALID_ARGUMENT for an unknown kind (the rest is checked by the store).
Result<StoredModel> FromProto(const v1::StoredModel& in);

}  // namespace locomem::service
