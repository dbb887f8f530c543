#include "locomem/stored_model.h"

#include "locomem/digest.h"

namespace locomem {

std::string_view ModelKindName(ModelKind kind) {
  switch (kind) {
    case ModelKind::kFusion:
      return "fusion";
  }
  return "unknown";
}

std::optional<ModelKind> ModelKindFromName(std::string_view name) {
  if (name == "fusion") return ModelKind::kFusion;
  return std::nullopt;
}

bool IsKnownModelKind(ModelKind kind) {
  return kind == ModelKind::kFusion;
}

std::string ModelId(ModelKind kind, std::int64_t version, std::string_view body) {
  return std::string(ModelKindName(kind)) + "-v" + std::to_string(version) + "-" +
         Sha256Hex(body).substr(0, 12);
}

Status ValidateModelKey(std::string_view ns, ModelKind kind) {
  if (ns.empty()) {
    return InvalidArgument(
        "model namespace is empty: name the LTM namespace (the deployment default is \"default\")");
  }
  if (ns.size() > kMaxModelNamespaceBytes) {
    return InvalidArgument("model namespace is longer than " + std::to_string(kMaxModelNamespaceBytes) +
                           " bytes");
  }
  for (char c : ns) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      return InvalidArgument("model namespace contains a control character");
    }
  }
  if (!IsKnownModelKind(kind)) {
    return InvalidArgument("model kind " + std::to_string(static_cast<int>(kind)) +
                           " is unknown (known: fusion)");
  }
  return Status::Ok();
}

Status ValidateModelForPut(const StoredModel& model) {
  LOCOMEM_RETURN_IF_ERROR(ValidateModelKey(model.ns, model.kind));
  if (model.body.empty()) return InvalidArgument("model body is empty");
  if (model.body.size() > kMaxModelBodyBytes) {
    return InvalidArgument("model body is " + std::to_string(model.body.size()) +
                           " bytes; memory stores model bodies of at most " +
                           std::to_string(kMaxModelBodyBytes) + " bytes (1 MiB)");
  }
  if (model.description.size() > kMaxModelDescriptionBytes) {
    return InvalidArgument("model description is " + std::to_string(model.description.size()) +
                           " bytes; at most " + std::to_string(kMaxModelDescriptionBytes) +
                           " bytes (4 KiB) are stored");
  }
  return Status::Ok();
}

}  // namespace locomem
