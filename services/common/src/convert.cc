// Modes, scores, perception and STM conversions.
#include "locomem/service/convert.h"

#include <string>

#include "locomem/modes.h"

namespace locomem::service {

v1::LocomotionMode ToProto(Mode mode) {
  return static_cast<v1::LocomotionMode>(static_cast<int>(mode));
}

Result<Mode> ModeFromProto(int mode, const char* field) {
  if (mode < 1 || mode > kModeCount) {
    return InvalidArgument(std::string(field) + " must be one of the 12 locomotion modes, got " +
                           (mode == 0 ? std::string("LOCOMOTION_MODE_UNSPECIFIED") : std::to_string(mode)));
  }
  return static_cast<Mode>(mode);
}

Result<std::optional<Mode>> OptionalModeFromProto(int mode, const char* field) {
  if (mode == 0) return std::optional<Mode>();
  LOCOMEM_ASSIGN_OR_RETURN(Mode m, ModeFromProto(mode, field));
  return std::optional<Mode>(m);
}

v1::LtmCategory ToProto(LtmCategory category) {
  return category == LtmCategory::kSafetyCritical ? v1::SAFETY_CRITICAL : v1::ROUTINE;
}

void ToProto(const Scores& in, v1::Scores* out) {
  out->set_confidence(in.confidence);
  out->set_vagueness(in.vagueness);
  out->set_discrepancy(in.discrepancy);
  out->set_importance(in.importance);
}

Scores FromProto(const v1::Scores& in) {
  Scores s;
  s.confidence = in.confidence();
  s.vagueness = in.vagueness();
  s.discrepancy = in.discrepancy();
  s.importance = in.importance();
  return s;
}

void ToProto(const Perception& in, v1::Perception* out) {
  out->set_mode(ToProto(in.mode));
  out->set_mode_name(std::string(ModeName(in.mode)));
  out->set_chain_of_thought(in.chain_of_thought);
  ToProto(in.scores, out->mutable_scores());
  out->set_environment(in.environment);
  out->set_primary_object(in.primary_object);
  out->clear_secondary_objects();
  for (const auto& o : in.secondary_objects) out->add_secondary_objects(o);
  out->set_spatial_relationship(in.spatial_relationship);
  out->set_short_summary(in.short_summary);
  out->clear_mode_probabilities();
  for (double p : in.mode_probabilities) out->add_mode_probabilities(p);
  out->set_needs_confirmation(in.needs_confirmation);
  out->set_confirmation_reason(in.confirmation_reason);
  out->clear_conflict();
  if (in.conflict) {
    v1::ModeConflict* c = out->mutable_conflict();
    c->set_command_mode(ToProto(in.conflict->command_mode));
    c->set_command_probability(in.conflict->command_probability);
    c->set_scene_mode(ToProto(in.conflict->scene_mode));
    c->set_scene_probability(in.conflict->scene_probability);
  }
}

Result<Perception> FromProto(const v1::Perception& in) {
  Perception p;
  if (in.mode() == v1::LOCOMOTION_MODE_UNSPECIFIED && !in.mode_name().empty()) {
    auto m = ModeFromName(in.mode_name());
    if (!m)
      return InvalidArgument("perception.mode_name '" + in.mode_name() + "' is not one of the 12 modes");
    p.mode = *m;
  } else {
    LOCOMEM_ASSIGN_OR_RETURN(p.mode, ModeFromProto(in.mode(), "perception.mode"));
  }
  p.chain_of_thought = in.chain_of_thought();
  if (in.has_scores()) p.scores = FromProto(in.scores());
  p.environment = in.environment();
  p.primary_object = in.primary_object();
  p.secondary_objects.assign(in.secondary_objects().begin(), in.secondary_objects().end());
  p.spatial_relationship = in.spatial_relationship();
  p.short_summary = in.short_summary();
  p.mode_probabilities.assign(in.mode_probabilities().begin(), in.mode_probabilities().end());
  p.needs_confirmation = in.needs_confirmation();
  p.confirmation_reason = in.confirmation_reason();
  if (in.has_conflict()) {
    ModeConflict c;
    LOCOMEM_ASSIGN_OR_RETURN(c.command_mode,
                             ModeFromProto(in.conflict().command_mode(), "perception.conflict.command_mode"));
    LOCOMEM_ASSIGN_OR_RETURN(c.scene_mode,
                             ModeFromProto(in.conflict().scene_mode(), "perception.conflict.scene_mode"));
    c.command_probability = in.conflict().command_probability();
    c.scene_probability = in.conflict().scene_probability();
    p.conflict = c;
  }
  return p;
}

void ToProto(const StmEntry& in, v1::StmEntry* out) {
  out->set_event_id(in.event_id);
  out->set_timestamp(in.timestamp);
  out->set_mode(ToProto(in.mode));
  out->set_command(in.command);
  out->set_environment(in.environment);
  out->set_primary_object(in.primary_object);
  out->set_short_summary(in.short_summary);
  ToProto(in.scores, out->mutable_scores());
}

Result<StmEntry> FromProto(const v1::StmEntry& in) {
  StmEntry e;
  e.event_id = in.event_id();
  e.timestamp = in.timestamp();
  LOCOMEM_ASSIGN_OR_RETURN(e.mode, ModeFromProto(in.mode(), "entry.mode"));
  e.command = in.command();
  e.environment = in.environment();
  e.primary_object = in.primary_object();
  e.short_summary = in.short_summary();
  if (in.has_scores()) e.scores = FromProto(in.scores());
  return e;
}

void ToProto(const StmContext& in, v1::GetStmContextResponse* out) {
  out->clear_entries();
  out->clear_lines();
  for (const auto& e : in.entries) ToProto(e, out->add_entries());
  for (const auto& l : in.lines) out->add_lines(l);
  out->set_has_newest(in.newest_timestamp.has_value());
  out->set_newest_timestamp(in.newest_timestamp.value_or(0.0));
  out->set_session_events(in.session_events);
}

Result<StmContext> FromProto(const v1::GetStmContextResponse& in) {
  StmContext c;
  for (const auto& e : in.entries()) {
    LOCOMEM_ASSIGN_OR_RETURN(auto entry, FromProto(e));
    c.entries.push_back(std::move(entry));
  }
  c.lines.assign(in.lines().begin(), in.lines().end());
  if (in.has_newest()) c.newest_timestamp = in.newest_timestamp();
  c.session_events = in.session_events();
  return c;
}

void ToProto(const memory::SessionSummary& in, v1::SessionInfo* out) {
  out->set_session_id(in.session_id);
  out->set_entries(in.entries);
  out->set_newest_timestamp(in.newest_timestamp);
}

memory::SessionSummary FromProto(const v1::SessionInfo& in) {
  return {in.session_id(), in.entries(), in.newest_timestamp()};
}

void ToProto(const memory::NamespaceStats& in, v1::NamespaceStats* out) {
  out->set_namespace_(in.ns);
  out->set_events(in.events);
  out->set_safety_critical(in.safety_critical);
  out->set_labelled(in.labelled);
  out->set_dimension(in.dimension);
  out->set_mean_importance(in.mean_importance);
}

memory::NamespaceStats FromProto(const v1::NamespaceStats& in) {
  memory::NamespaceStats s;
  s.ns = in.namespace_();
  s.events = in.events();
  s.safety_critical = in.safety_critical();
  s.labelled = in.labelled();
  s.dimension = in.dimension();
  s.mean_importance = in.mean_importance();
  return s;
}

}  // namespace locomem::service
