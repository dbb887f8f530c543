// Fitted models that long-term memory keeps per namespace (docs/MEMORY.md,
// "Fitted models"): a model fitted on a namespace's labelled events (e.g. the
// local backend's evidence fusion) is stored with that namespace, versioned,
// so every replica and every evaluation of the namespace uses the same one.
//
// Thread safety: all functions are pure.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "locomem/status.h"

namespace locomem {

/// Kinds of fitted models memory keeps per namespace (typed, not strings).
enum class ModelKind : int { kFusion = 1 };

/// "fusion"; "unknown" for a value outside the enum.
std::string_view ModelKindName(ModelKind kind);
/// The kind named `name` ("fusion"); nullopt for any other name.
std::optional<ModelKind> ModelKindFromName(std::string_view name);
/// True for a value of the enum (a cast integer may be anything).
bool IsKnownModelKind(ModelKind kind);

/// Largest model body memory stores (1 MiB).
inline constexpr std::size_t kMaxModelBodyBytes = 1024 * 1024;
/// Largest model description memory stores (4 KiB).
inline constexpr std::size_t kMaxModelDescriptionBytes = 4 * 1024;
/// Longest namespace a model may be stored under.
inline constexpr std::size_t kMaxModelNamespaceBytes = 128;

/// A fitted model stored with a namespace's long-term memory. The body is the
/// model's own serialisation (JSON), opaque to memory.
struct StoredModel {
  /// LTM namespace ("" is invalid: callers name the deployment default, as
  /// other calls default to it).
  std::string ns;
  ModelKind kind = ModelKind::kFusion;
  /// Assigned by the store on Put: 1, 2, ... per (ns, kind).
  std::int64_t version = 0;
  /// Assigned on Put: "<kind>-v<version>-<first 12 hex of SHA-256(body)>".
  std::string id;
  /// At most kMaxModelBodyBytes (INVALID_ARGUMENT above, saying so); not empty.
  std::string body;
  /// Free text, e.g. "fitted on 113 labelled events"; at most kMaxModelDescriptionBytes.
  std::string description;
  /// Wall-clock seconds (Unix time), assigned on Put.
  double created_at = 0.0;
};

/// The id a model of `kind` and `body` gets as version `version`:
/// "fusion-v3-1a2b3c4d5e6f".
std::string ModelId(ModelKind kind, std::int64_t version, std::string_view body);

/// Checks a namespace and kind of a model call: INVALID_ARGUMENT for an empty
/// namespace (naming the default), one longer than kMaxModelNamespaceBytes or
/// with a control character, or a kind outside ModelKind.
Status ValidateModelKey(std::string_view ns, ModelKind kind);
/// ValidateModelKey plus the body (not empty, at most kMaxModelBodyBytes) and
/// description (at most kMaxModelDescriptionBytes) of a model to store.
/// Version, id and created_at are ignored (the store assigns them).
Status ValidateModelForPut(const StoredModel& model);

}  // namespace locomem
