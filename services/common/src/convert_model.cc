// Fitted-model conversions.
#include "locomem/service/convert.h"

namespace locomem::service {

v1::ModelKind ToProto(ModelKind kind) {
  switch (kind) {
    case ModelKind::kFusion:
      return v1::MODEL_KIND_FUSION;
  }
  return v1::MODEL_KIND_UNSPECIFIED;
}

Result<ModelKind> ModelKindFromProto(int kind, const char* field) {
  switch (kind) {
    case v1::MODEL_KIND_FUSION:
      return ModelKind::kFusion;
    case v1::MODEL_KIND_UNSPECIFIED:
      return InvalidArgument(std::string(field) + " is required (MODEL_KIND_FUSION)");
    default:
      return InvalidArgument(std::string(field) + " " + std::to_string(kind) + " is not a known model kind");
  }
}

void ToProto(const StoredModel& in, v1::StoredModel* out, bool with_body) {
  out->set_namespace_(in.ns);
  out->set_kind(ToProto(in.kind));
  out->set_version(in.version);
  out->set_id(in.id);
  if (with_body) {
    out->set_body(in.body);
  } else {
    out->clear_body();
  }
  out->set_description(in.description);
  out->set_created_at(in.created_at);
}

Result<StoredModel> FromProto(const v1::StoredModel& in) {
  StoredModel m;
  m.ns = in.namespace_();
  LOCOMEM_ASSIGN_OR_RETURN(m.kind, ModelKindFromProto(in.kind(), "model.kind"));
  m.version = in.version();
  m.id = in.id();
  m.body = in.body();
  m.description = in.description();
  m.created_at = in.created_at();
  return m;
}

}  // namespace locomem::service
