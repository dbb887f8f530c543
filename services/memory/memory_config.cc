#include "memory_config.h"

#include "locomem/service/memory_sections.h"

namespace locomem::memory_service {
namespace {

Status ApplyRoot(const config::Section& root, MemoryServiceConfig* c) {
  LOCOMEM_RETURN_IF_ERROR(
      root.CheckKeys({"listen", "db", "metrics_listen", "max_message_bytes", "maintenance_interval_seconds",
                      "shutdown_grace_seconds", "stm", "ltm", "security"}));
  LOCOMEM_RETURN_IF_ERROR(root.String("listen", &c->listen));
  LOCOMEM_RETURN_IF_ERROR(root.String("db", &c->db));
  LOCOMEM_RETURN_IF_ERROR(root.String("metrics_listen", &c->metrics_listen));
  LOCOMEM_RETURN_IF_ERROR(root.Int("max_message_bytes", &c->max_message_bytes));
  LOCOMEM_RETURN_IF_ERROR(root.Seconds("maintenance_interval_seconds", &c->maintenance_interval));
  LOCOMEM_RETURN_IF_ERROR(root.Seconds("shutdown_grace_seconds", &c->shutdown_grace));
  LOCOMEM_RETURN_IF_ERROR(service::ParseStmSection(root.Child("stm"), &c->stm));
  LOCOMEM_RETURN_IF_ERROR(service::ParseLtmSection(root.Child("ltm"), &c->ltm));
  return security::ParseSecuritySection(root.Child("security"), &c->security);
}

}  // namespace

Status ApplyYaml(const std::string& yaml_text, const std::string& source, MemoryServiceConfig* c,
                 config::Recorder* recorder) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::ParseYaml(yaml_text, source));
  return ApplyRoot(config::Section::Root(root, source, recorder), c);
}

Status ApplyYamlFile(const std::string& path, MemoryServiceConfig* c, config::Recorder* recorder) {
  LOCOMEM_ASSIGN_OR_RETURN(YAML::Node root, config::LoadYamlFile(path));
  return ApplyRoot(config::Section::Root(root, path, recorder), c);
}

Status ApplyEnv(MemoryServiceConfig* c, const config::Environment& env) {
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_LISTEN", &c->listen));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_DB", &c->db));
  LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_MEMORY_METRICS_LISTEN", &c->metrics_listen));
  LOCOMEM_RETURN_IF_ERROR(env.OverrideEnum("LOCOMEM_MEMORY_INDEX", &c->ltm.index, service::IndexKindNames()));
  LOCOMEM_RETURN_IF_ERROR(env.OverrideEnum("LOCOMEM_MEMORY_SYNC", &c->ltm.sync, service::SyncModeNames()));
  LOCOMEM_RETURN_IF_ERROR(service::ApplyLtmEnv(env, &c->ltm));
  LOCOMEM_RETURN_IF_ERROR(
      env.OverrideSeconds("LOCOMEM_MEMORY_MAINTENANCE_INTERVAL", &c->maintenance_interval));
  return security::ApplySecurityEnv(c->security, env);
}

Status Validate(const MemoryServiceConfig& c) {
  if (c.listen.empty()) return InvalidArgument("listen address is empty");
  if (c.db.empty() && c.ltm.store == memory::StoreKind::kSqlite) return InvalidArgument("db path is empty");
  if (c.max_message_bytes < 1024) return InvalidArgument("max_message_bytes must be >= 1024");
  LOCOMEM_RETURN_IF_ERROR(memory::ValidateStmConfig(c.stm));
  return memory::ValidateLtmConfig(c.ltm);
}

}  // namespace locomem::memory_service
