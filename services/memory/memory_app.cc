#include "memory_app.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>

#include "locomem/memory/decision_log.h"

namespace locomem::memory_service {
namespace {

constexpr auto kGaugeRefresh = std::chrono::seconds(5);
constexpr auto kTick = std::chrono::milliseconds(250);
// A namespace counts as due once 90% of the maintenance interval has passed
// since any replica maintained it, so that replicas whose timers drift a
// little do not skip a round between them.
constexpr double kMaintenanceClaimShare = 0.9;

std::string HostOf(const std::string& address) {
  const auto colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

}  // namespace

MemoryApp::MemoryApp(MemoryServiceConfig config) : config_(std::move(config)) {}

MemoryApp::~MemoryApp() {
  (void)Shutdown();
}

Status MemoryApp::Start() {
  LOCOMEM_RETURN_IF_ERROR(Validate(config_));
  // Security first: bad TLS files or token files fail before anything opens.
  LOCOMEM_ASSIGN_OR_RETURN(security_, security::ServerSecurity::Create(config_.security, "locomem-memory"));
  // The registry only: /metrics is served below behind the access rules.
  LOCOMEM_ASSIGN_OR_RETURN(metrics_server_, service::MetricsServer::Start(""));
  auto& registry = metrics_server_->registry();
  rpc_metrics_ = std::make_unique<service::RpcMetrics>(registry, "locomem_memory");
  events_gauge_ = &prometheus::BuildGauge()
                       .Name("locomem_memory_ltm_events")
                       .Help("LTM events stored, by namespace")
                       .Register(registry);
  sessions_gauge_ = &prometheus::BuildGauge()
                         .Name("locomem_memory_stm_sessions")
                         .Help("Live STM sessions")
                         .Register(registry)
                         .Add({});
  maintenance_runs_ = &prometheus::BuildCounter()
                           .Name("locomem_memory_maintenance_runs_total")
                           .Help("Background LTM maintenance runs")
                           .Register(registry)
                           .Add({});
  maintenance_skipped_ = &prometheus::BuildCounter()
                              .Name("locomem_memory_maintenance_skipped_total")
                              .Help("Namespaces whose due maintenance another replica of the database ran")
                              .Register(registry)
                              .Add({});
  pruned_total_ = &prometheus::BuildCounter()
                       .Name("locomem_memory_ltm_pruned_total")
                       .Help("LTM events pruned by background maintenance")
                       .Register(registry)
                       .Add({});
  // Replicas over one PostgreSQL LTM (0 over SQLite): what to alert on.
  follow_lag_ = &prometheus::BuildGauge()
                     .Name("locomem_memory_ltm_follow_lag_seconds")
                     .Help("Seconds since the LTM last caught up with the PostgreSQL change log")
                     .Register(registry)
                     .Add({});
  applied_sequence_ = &prometheus::BuildGauge()
                           .Name("locomem_memory_ltm_applied_sequence")
                           .Help("PostgreSQL change-log sequence applied to this replica's LTM index")
                           .Register(registry)
                           .Add({});
  lagging_gauge_ = &prometheus::BuildGauge()
                        .Name("locomem_memory_ltm_lagging")
                        .Help("1 while health is NOT_SERVING for lag (ltm.postgres.max_lag_seconds)")
                        .Register(registry)
                        .Add({});

  memory::EmbeddedMemoryConfig mc;
  mc.db_path = config_.db;
  mc.stm = config_.stm;
  mc.ltm = config_.ltm;
  auto memory = memory::EmbeddedMemory::Open(mc);
  if (!memory.ok()) return memory.status().WithContext("opening the LTM database");
  memory_ = std::move(*memory);
  service_ = std::make_unique<MemoryServiceImpl>(*memory_, *rpc_metrics_, *security_, DecisionReaders());

  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  int port = 0;
  if (Status listening = security_->AddListeningPort(builder, config_.listen, &port); !listening.ok()) {
    (void)memory_->Close();
    return listening;
  }
  builder.SetMaxReceiveMessageSize(config_.max_message_bytes);
  builder.SetMaxSendMessageSize(config_.max_message_bytes);
  // Clients may ping every 10 s without data (keepalive); refuse faster pings.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // No SO_REUSEPORT: a second process on the same port fails to start.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.RegisterService(service_.get());
  server_ = builder.BuildAndStart();
  if (!server_ || port == 0) {
    server_.reset();
    (void)memory_->Close();
    return Unavailable("cannot listen on '" + config_.listen + "' (address in use or invalid)");
  }
  bound_address_ = HostOf(config_.listen) + ":" + std::to_string(port);
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus("locomem.v1.MemoryService", true);
  RefreshGauges();
  if (Status metrics = ServeMetrics(); !metrics.ok()) {
    server_->Shutdown();
    server_.reset();
    (void)memory_->Close();
    return metrics;
  }
  housekeeping_ = std::thread([this] { Housekeeping(); });
  spdlog::info("locomem-memory listening on {} ({}, access control {}, db {}, stm {}, index {}, metrics {})",
               bound_address_, config_.security.tls.enabled() ? "TLS" : "plaintext",
               security_->auth_enabled() ? "on" : "DISABLED", memory_->ltm().database_name(),
               memory_->stm().Describe(), memory::IndexKindName(config_.ltm.index),
               metrics_address_.empty() ? std::string("off") : "on " + metrics_address_);
  return Status::Ok();
}

Status MemoryApp::ServeMetrics() {
  if (config_.metrics_listen.empty()) return Status::Ok();
  const auto colon = config_.metrics_listen.rfind(':');
  if (colon == std::string::npos)
    return InvalidArgument("metrics_listen: '" + config_.metrics_listen + "' is not HOST:PORT");
  const std::string host = config_.metrics_listen.substr(0, colon);
  const int port = std::atoi(config_.metrics_listen.c_str() + colon + 1);
  security::HttpConnectionLimits limits;
  limits.threads = 2;
  limits.max_connections = 16;
  LOCOMEM_ASSIGN_OR_RETURN(metrics_http_, security::MakeGuardedHttpServer(config_.security.tls, limits));
  // The same tokens and roles as the gRPC port (GET /metrics: role admin).
  rest::HttpGuard guard(*metrics_http_, security_);
  metrics_http_->Get("/metrics", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(metrics_server_->Serialize(), "text/plain; version=0.0.4; charset=utf-8");
  });
  const int bound = port == 0 ? metrics_http_->bind_to_any_port(host)
                              : (metrics_http_->bind_to_port(host, port) ? port : -1);
  if (bound <= 0)
    return Unavailable("cannot serve metrics on '" + config_.metrics_listen +
                       "' (address in use or not local)");
  metrics_address_ = host + ":" + std::to_string(bound);
  metrics_thread_ = std::thread([this] { metrics_http_->listen_after_bind(); });
  return Status::Ok();
}

void MemoryApp::RefreshGauges() {
  if (auto sessions = memory_->stm().SessionCount(); sessions.ok()) {
    sessions_gauge_->Set(static_cast<double>(*sessions));
  }
  auto stats = memory_->ltm().Stats("");
  if (!stats.ok()) return;
  // Label values stay a bounded set: the largest namespaces by name, the rest
  // summed under "(other)".
  std::sort(stats->begin(), stats->end(), [](const auto& a, const auto& b) { return a.events > b.events; });
  double other = 0;
  for (std::size_t i = 0; i < stats->size(); ++i) {
    const auto& s = (*stats)[i];
    if (i < kMaxNamespaceLabels) {
      events_gauge_->Add({{"namespace", s.ns}}).Set(static_cast<double>(s.events));
    } else {
      other += static_cast<double>(s.events);
    }
  }
  if (stats->size() > kMaxNamespaceLabels) events_gauge_->Add({{"namespace", "(other)"}}).Set(other);
}

void MemoryApp::UpdateLagHealth() {
  const double max_lag = config_.ltm.postgres.max_lag_seconds;
  const auto lag = memory_->ltm().follow_lag_seconds();
  if (lag) {
    follow_lag_->Set(*lag);
    applied_sequence_->Set(static_cast<double>(memory_->ltm().applied_sequence()));
  }
  if (!lag || max_lag <= 0.0) return;
  const bool behind = *lag > max_lag;
  std::lock_guard lock(mu_);
  if (stopping_ || behind == lagging_) return;
  lagging_ = behind;
  lagging_gauge_->Set(behind ? 1.0 : 0.0);
  auto* health = server_->GetHealthCheckService();
  health->SetServingStatus(!behind);
  health->SetServingStatus("locomem.v1.MemoryService", !behind);
  if (behind) {
    spdlog::warn(
        "NOT_SERVING: the LTM has not caught up with PostgreSQL for {:.1f} s (ltm.postgres.max_lag_seconds "
        "{})",
        *lag, max_lag);
  } else {
    spdlog::info("SERVING again: the LTM caught up with PostgreSQL");
  }
}

void MemoryApp::Housekeeping() {
  auto next_gauges = std::chrono::steady_clock::now() + kGaugeRefresh;
  auto next_maintenance = std::chrono::steady_clock::now() + config_.maintenance_interval;
  std::unique_lock lock(mu_);
  while (!stopping_) {
    cv_.wait_for(lock, kTick, [this] { return stopping_; });
    if (stopping_) break;
    lock.unlock();
    const auto now = std::chrono::steady_clock::now();
    if (config_.maintenance_interval.count() > 0 && now >= next_maintenance) {
      // as_of = each namespace's newest event time (capture times may be a
      // replay's own clock), clamped to the wall clock by the store so that
      // one event from the future cannot age all the others.
      // Once per namespace and interval across every replica of a shared
      // database (LtmStore::MaintainDue); a replica that finds it done
      // elsewhere counts a skip.
      const double interval = std::chrono::duration<double>(config_.maintenance_interval).count();
      auto due = memory_->ltm().MaintainDue(interval * kMaintenanceClaimShare);
      if (due.ok()) {
        const memory::MaintenanceReport& report = due->report;
        if (!due->ran.empty()) maintenance_runs_->Increment();
        maintenance_skipped_->Increment(static_cast<double>(due->skipped.size()));
        pruned_total_->Increment(static_cast<double>(report.pruned));
        if (report.decayed > 0 || report.pruned > 0) {
          spdlog::info("maintenance: {} decayed, {} pruned ({} namespaces here, {} elsewhere)",
                       report.decayed, report.pruned, due->ran.size(), due->skipped.size());
        }
      } else {
        spdlog::warn("maintenance failed: {}", due.status().ToString());
      }
      next_maintenance = now + config_.maintenance_interval;
    }
    UpdateLagHealth();
    if (now >= next_gauges) {
      // Sessions are also evicted when touched; this sweep frees the ones
      // never touched again. A failed sweep (the STM database unreachable)
      // is retried next time; the calls that need the database report it.
      (void)memory_->stm().EvictIdle();
      RefreshGauges();
      next_gauges = now + kGaugeRefresh;
    }
    lock.lock();
  }
}

Status MemoryApp::Shutdown() {
  {
    std::lock_guard lock(mu_);
    if (stopped_) return Status::Ok();
    stopped_ = true;
    stopping_ = true;
  }
  cv_.notify_all();
  if (server_) {
    auto* health = server_->GetHealthCheckService();
    health->SetServingStatus(false);
    health->SetServingStatus("locomem.v1.MemoryService", false);
    server_->Shutdown(std::chrono::system_clock::now() + config_.shutdown_grace);
    server_->Wait();
  }
  if (housekeeping_.joinable()) housekeeping_.join();
  if (metrics_http_) metrics_http_->stop();
  if (metrics_thread_.joinable()) metrics_thread_.join();
  Status s;
  if (memory_) s = memory_->Close();
  spdlog::info("locomem-memory stopped{}", s.ok() ? "" : " (close failed: " + s.ToString() + ")");
  return s;
}

memory::DecisionLogOpener MemoryApp::DecisionReaders() const {
  if (config_.ltm.store == memory::StoreKind::kPostgres) {
    const memory::PostgresOptions options = config_.ltm.postgres;
    return [options] { return memory::OpenPostgresDecisionLog(options); };
  }
  const std::string path = config_.db;
  if (path.empty() || path == ":memory:" || path.starts_with("file::memory:")) return nullptr;
  return [path] { return memory::OpenSqliteDecisionLog(path); };
}

}  // namespace locomem::memory_service
