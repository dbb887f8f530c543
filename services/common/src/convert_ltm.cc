// LTM event, hit and query conversions.
#include "locomem/service/convert.h"

namespace locomem::service {

void ToProto(const LtmEvent& in, v1::LtmEvent* out, bool with_embeddings) {
  out->set_id(in.id);
  out->set_namespace_(in.ns);
  out->clear_text_embedding();
  out->clear_image_embedding();
  if (with_embeddings) {
    out->mutable_text_embedding()->Add(in.text_embedding.begin(), in.text_embedding.end());
    out->mutable_image_embedding()->Add(in.image_embedding.begin(), in.image_embedding.end());
  }
  out->set_mode(ToProto(in.mode));
  ToProto(in.scores, out->mutable_scores());
  out->set_command(in.command);
  out->set_summary(in.summary);
  out->set_timestamp(in.timestamp);
  out->set_importance(in.importance);
  out->set_last_reinforced(in.last_reinforced);
  out->set_access_count(in.access_count);
  out->set_category(ToProto(in.category));
  out->set_confirmed_mode(in.confirmed_mode ? ToProto(*in.confirmed_mode) : v1::LOCOMOTION_MODE_UNSPECIFIED);
  out->set_session_id(in.session_id);
  out->clear_frame_set();
  if (with_embeddings) out->mutable_frame_set()->Add(in.frame_set.begin(), in.frame_set.end());
  out->set_label_source(static_cast<v1::LabelSource>(in.label_source));
}

Result<LtmEvent> FromProto(const v1::LtmEvent& in) {
  LtmEvent e;
  e.id = in.id();
  e.ns = in.namespace_();
  e.text_embedding.assign(in.text_embedding().begin(), in.text_embedding().end());
  e.image_embedding.assign(in.image_embedding().begin(), in.image_embedding().end());
  LOCOMEM_ASSIGN_OR_RETURN(e.mode, ModeFromProto(in.mode(), "event.mode"));
  if (in.has_scores()) e.scores = FromProto(in.scores());
  e.command = in.command();
  e.summary = in.summary();
  e.timestamp = in.timestamp();
  e.importance = in.importance();
  e.last_reinforced = in.last_reinforced();
  e.access_count = in.access_count();
  e.category = in.category() == v1::SAFETY_CRITICAL ? LtmCategory::kSafetyCritical : LtmCategory::kRoutine;
  LOCOMEM_ASSIGN_OR_RETURN(e.confirmed_mode,
                           OptionalModeFromProto(in.confirmed_mode(), "event.confirmed_mode"));
  e.session_id = in.session_id();
  e.frame_set.assign(in.frame_set().begin(), in.frame_set().end());
  switch (in.label_source()) {
    case v1::LABEL_SOURCE_PREDICTION:
      e.label_source = LabelSource::kPrediction;
      break;
    case v1::LABEL_SOURCE_SELF_LABELLED:
      e.label_source = LabelSource::kSelfLabelled;
      break;
    case v1::LABEL_SOURCE_GUARD_OVERRIDE:
      e.label_source = LabelSource::kGuardOverride;
      break;
    default:
      return InvalidArgument("event.label_source " + std::to_string(static_cast<int>(in.label_source())) +
                             " is not a known label source");
  }
  return e;
}

void ToProto(const LtmHit& in, v1::LtmHit* out, bool with_embeddings) {
  ToProto(in.event, out->mutable_event(), with_embeddings);
  out->set_text_similarity(in.text_similarity);
  out->set_image_similarity(in.image_similarity);
  out->set_similarity(in.similarity);
  out->set_penalty(in.penalty);
  out->set_composite(in.composite);
}

Result<LtmHit> FromProto(const v1::LtmHit& in) {
  LtmHit h;
  LOCOMEM_ASSIGN_OR_RETURN(h.event, FromProto(in.event()));
  h.text_similarity = in.text_similarity();
  h.image_similarity = in.image_similarity();
  h.similarity = in.similarity();
  h.penalty = in.penalty();
  h.composite = in.composite();
  return h;
}

void ToProto(const LtmQuery& in, v1::QueryLtmRequest* out) {
  out->set_namespace_(in.ns);
  out->clear_text_embedding();
  out->clear_image_embedding();
  out->mutable_text_embedding()->Add(in.text_embedding.begin(), in.text_embedding.end());
  out->mutable_image_embedding()->Add(in.image_embedding.begin(), in.image_embedding.end());
  out->set_discrepancy(in.discrepancy);
  out->set_top_k(in.top_k);
  out->set_no_reinforce(!in.reinforce);
  out->set_as_of(in.as_of);
  out->clear_frame_set();
  out->mutable_frame_set()->Add(in.frame_set.begin(), in.frame_set.end());
}

LtmQuery FromProto(const v1::QueryLtmRequest& in) {
  LtmQuery q;
  q.ns = in.namespace_();
  q.text_embedding.assign(in.text_embedding().begin(), in.text_embedding().end());
  q.image_embedding.assign(in.image_embedding().begin(), in.image_embedding().end());
  q.discrepancy = in.discrepancy();
  q.top_k = in.top_k();
  q.reinforce = !in.no_reinforce();
  q.as_of = in.as_of();
  q.frame_set.assign(in.frame_set().begin(), in.frame_set().end());
  return q;
}

}  // namespace locomem::service
