#include "locomem/prediction/app.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <thread>

#include "locomem/agent/agent.h"
#include "locomem/agent/image_threads.h"
#include "locomem/memory/decision_log.h"
#include "locomem/memory/embedded_memory.h"
#include "locomem/prediction/decision_grpc_service.h"
#include "locomem/prediction/grpc_service.h"
#include "locomem/prediction/stream_writer.h"
#include "locomem/service/remote_decisions.h"
#include "locomem/service/remote_memory.h"
#include "locomem/service/remote_memory_config.h"

namespace locomem::prediction {

namespace {
constexpr const char* kServiceName = "locomem.v1.PredictionService";
}

App::App(PredictionConfig cfg) : cfg_(std::move(cfg)) {}

App::~App() {
  Shutdown();
}

Result<std::shared_ptr<memory::MemoryBackend>> App::OpenMemory() {
  if (cfg_.memory.address.embedded()) {
    LOCOMEM_ASSIGN_OR_RETURN(auto embedded, memory::EmbeddedMemory::Open(cfg_.memory.embedded));
    spdlog::info("embedded memory open (db {})", cfg_.memory.embedded.db_path);
    return std::shared_ptr<memory::MemoryBackend>(std::move(embedded));
  }
  // TLS/mTLS and the API token of memory.remote (the token is never logged).
  std::string how;
  service::RemoteMemoryOptions o;
  const std::string& target = cfg_.memory.address.remote_target();
  o.target = target;
  o.default_timeout = cfg_.memory.call_timeout;
  o.load_balancing = cfg_.memory.load_balancing;
  LOCOMEM_ASSIGN_OR_RETURN(auto remote, service::ConnectRemoteMemory(std::move(o), cfg_.memory.remote, &how));
  const std::string service_config = service::MemoryChannelServiceConfig(target, cfg_.memory.load_balancing);
  spdlog::info("remote memory service at {} ({}, load balancing {})", target, how,
               service_config.empty() ? std::string("gRPC default") : service_config);
  return std::shared_ptr<memory::MemoryBackend>(std::move(remote));
}

std::shared_ptr<memory::DecisionRecorder> App::DecisionRecorderOf(
    const std::shared_ptr<memory::MemoryBackend>& store, std::string* why_none) const {
  if (!cfg_.decisions.enabled) {
    *why_none = "decisions.enabled is false";
    return nullptr;
  }
  if (auto remote = std::dynamic_pointer_cast<service::RemoteMemory>(store)) {
    // The memory service stores each record with its event and owns the chain.
    spdlog::info("decision records are stored by the remote memory service at {}",
                 cfg_.memory.address.ToString());
    return service::MakeRemoteDecisionRecorder(std::move(remote));
  }
  auto embedded = std::dynamic_pointer_cast<memory::EmbeddedMemory>(store);
  if (!embedded) {
    *why_none =
        "memory " + cfg_.memory.address.ToString() + " is neither the embedded memory nor a locomem-memory";
    return nullptr;
  }
  // The recorder borrows the store's LTM: it shares the memory's ownership.
  auto recorder = memory::MakeLtmDecisionRecorder(embedded->ltm());
  auto owner = std::make_shared<
      std::pair<std::shared_ptr<memory::EmbeddedMemory>, std::shared_ptr<memory::DecisionRecorder>>>(
      embedded, recorder);
  return std::shared_ptr<memory::DecisionRecorder>(owner, recorder.get());
}

std::shared_ptr<DecisionAccess> App::DecisionAccessOf(const std::shared_ptr<memory::MemoryBackend>& store,
                                                      bool recording, const std::string& why_none) const {
  if (!recording) return DecisionAccess::Unavailable(why_none);
  if (auto remote = std::dynamic_pointer_cast<service::RemoteMemory>(store))
    return DecisionAccess::Open(service::RemoteDecisionLogOpener(std::move(remote)), cfg_.agent.pipeline.ns);
  const memory::LtmConfig& ltm = cfg_.memory.embedded.ltm;
  if (ltm.store == memory::StoreKind::kPostgres) {
    const memory::PostgresOptions options = ltm.postgres;
    return DecisionAccess::Open([options] { return memory::OpenPostgresDecisionLog(options); },
                                cfg_.agent.pipeline.ns);
  }
  const std::string& path = cfg_.memory.embedded.db_path;
  // Another connection cannot see an in-memory database.
  if (path.empty() || path == ":memory:" || path.starts_with("file::memory:"))
    return DecisionAccess::Unavailable(
        "the embedded memory's database is in memory (memory.embedded.db_path '" + path +
        "'), where no other connection can read it");
  return DecisionAccess::Open([path] { return memory::OpenSqliteDecisionLog(path); }, cfg_.agent.pipeline.ns);
}

Result<std::unique_ptr<agent::Agent>> App::MakeAgent() {
  agent::AgentConfig ac = cfg_.agent;
  // The pipelines forget a session's threshold when its STM does (memory.stm.idle_eviction_seconds).
  ac.pipeline.session_idle_eviction = cfg_.memory.embedded.stm.idle_eviction;
  fallback_metrics_ = std::make_unique<FallbackMetrics>(*metrics_.registry(), FallbackMetrics::Llm());
  agent::AgentOptions ao;
  ao.memory = memory_->memory();
  ao.all_backends = true;
  ao.backend_fallbacks = fallback_metrics_.get();
  ao.cascade_observer = [this]() -> agent::cascade::CascadeObserver* {
    cascade_metrics_ = std::make_unique<CascadeMetrics>(*metrics_.registry());
    return cascade_metrics_.get();
  };
  ao.recognizer_fallbacks = &metrics_.speech().fallbacks();
  ao.on_heard = [&speech = metrics_.speech()](const Status& outcome,
                                              const std::optional<agent::HeardCommand>& heard,
                                              double seconds) { speech.Observe(outcome, heard, seconds); };
  return agent::Agent::Create(ac, std::move(ao));
}

Status App::Start() {
  LOCOMEM_RETURN_IF_ERROR(ValidateConfig(cfg_));
  LOCOMEM_RETURN_IF_ERROR(agent::SetImageLibraryThreads(cfg_.server.image_threads));
  // First: bad TLS or token files fail before the store opens.
  LOCOMEM_ASSIGN_OR_RETURN(security_, security::ServerSecurity::Create(cfg_.security, "locomem-prediction"));
  LOCOMEM_ASSIGN_OR_RETURN(auto store, OpenMemory());
  MemoryLink::Options link_opts;
  link_opts.remote = !cfg_.memory.address.embedded();
  link_opts.call_timeout = cfg_.memory.call_timeout;
  link_opts.probe_interval = cfg_.memory.probe_interval;
  std::string no_records;
  std::shared_ptr<memory::DecisionRecorder> decisions = DecisionRecorderOf(store, &no_records);
  decision_access_ = DecisionAccessOf(store, decisions != nullptr, no_records);
  if (decisions && decision_access_->available() && !cfg_.decisions.config_hash.empty()) {
    // A replay runs under the configuration its record names.
    if (Status s = decision_access_->RecordConfig(cfg_.decisions.config_hash, cfg_.decisions.config_text);
        !s.ok())
      spdlog::warn("decision records: the configuration was not stored (replays need --config): {}",
                   s.ToString());
  }
  if (decisions && decision_access_->available()) {
    // Inputs kept under an earlier policy are pruned too, whatever keep_inputs says now.
    memory::InputRetention retention;
    retention.retention_days = cfg_.decisions.retention_days;
    retention.max_bytes = cfg_.decisions.inputs_max_mb << 20;
    pruner_ = std::make_unique<InputsPruner>(decision_access_->opener(), retention,
                                             cfg_.decisions.prune_interval, metrics_);
  }
  memory_ = std::make_unique<MemoryLink>(std::move(store), link_opts);

  LOCOMEM_ASSIGN_OR_RETURN(auto agent, MakeAgent());
  LogicOptions lo;
  lo.frame_limits = cfg_.frames;
  lo.default_timeout = cfg_.server.default_timeout;
  lo.admission.decision_budget = cfg_.server.decision_budget;
  lo.budget_from_capture = cfg_.server.decision_budget_from_capture;
  lo.admission.overload = *OverloadActionFromName(cfg_.server.overload_action);
  lo.admission.max_queued_per_session = cfg_.server.max_queued_per_session;
  lo.admission.max_outstanding_per_principal = cfg_.server.max_outstanding_per_principal;
  lo.executor.workers = cfg_.server.workers;
  lo.executor.thread_nice = cfg_.server.worker_nice;
  lo.executor.max_pending = cfg_.server.max_pending;
  lo.speech.workers = cfg_.server.speech_workers > 0
                          ? cfg_.server.speech_workers
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  lo.speech.max_pending = cfg_.server.speech_max_queued;
  lo.speech.thread_nice = cfg_.server.speech_nice;
  lo.speech_budget = cfg_.server.speech_budget;
  lo.clock.max_future_seconds = cfg_.server.max_clock_skew_seconds;
  lo.clock.max_age_seconds = cfg_.server.max_event_age_seconds;
  lo.decisions = std::move(decisions);
  lo.config_hash = cfg_.decisions.config_hash;
  lo.config_version = cfg_.decisions.config_version;
  lo.keep_inputs = *memory::KeepInputsFromName(cfg_.decisions.keep_inputs);
  lo.decision_access = decision_access_;
  logic_ = std::make_unique<PredictionLogic>(std::move(lo), std::move(agent), *memory_, metrics_);

  LOCOMEM_RETURN_IF_ERROR(BuildGrpcServer());
  if (!cfg_.server.http_listen.empty()) {
    LOCOMEM_ASSIGN_OR_RETURN(const auto hp, SplitHostPort(cfg_.server.http_listen));
    HttpGateway::Options go;
    go.max_body_bytes = cfg_.server.http_max_body_bytes;
    go.connections.threads = static_cast<std::size_t>(cfg_.server.http_threads);
    go.connections.max_connections = static_cast<std::size_t>(cfg_.server.http_max_connections);
    go.connections.max_connections_per_client =
        static_cast<std::size_t>(cfg_.server.http_max_connections_per_client);
    go.connections.header_timeout = cfg_.server.http_header_timeout;
    go.connections.io_timeout = cfg_.server.http_io_timeout;
    go.connections.min_body_bytes_per_second = cfg_.server.http_min_body_bytes_per_second;
    go.connections.keep_alive_timeout = cfg_.server.http_keep_alive_timeout;
    go.connections.reuse_port = cfg_.server.reuse_port;
    go.tls = cfg_.security.tls;
    go.decisions = decision_access_;
    gateway_ = std::make_unique<HttpGateway>(
        *logic_, metrics_, [this] { return Health(); }, go, security_);
    LOCOMEM_RETURN_IF_ERROR(gateway_->Bind(hp.first, hp.second));
    gateway_->Start();
  }
  // Health follows memory reachability from here on.
  memory_->AddListener([this](bool reachable) { OnMemoryReachable(reachable); });
  memory_->Start();
  OnMemoryReachable(memory_->reachable());
  health_thread_ = std::thread([this] { WatchLoad(); });
  spdlog::info(
      "locomem-prediction: gRPC on port {} ({}, access control {}), REST on {}, memory {}, backend {}, {} "
      "workers, {} image threads",
      grpc_port_, cfg_.security.tls.enabled() ? "TLS" : "plaintext",
      security_->auth_enabled() ? "on" : "DISABLED",
      gateway_ ? std::to_string(gateway_->port()) : std::string("(disabled)"), cfg_.memory.address.ToString(),
      agent::BackendKindName(cfg_.agent.backend), cfg_.server.workers, agent::ImageLibraryThreads());
  return Status::Ok();
}

Status App::BuildGrpcServer() {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  StreamWriter::Options streams;
  streams.max_queued = cfg_.server.stream_max_queued_results;
  streams.stall_timeout = cfg_.server.stream_stall_timeout;
  streams.max_outstanding = cfg_.server.stream_max_outstanding_events;
  CallLimits calls;
  calls.max_calls_per_principal = cfg_.server.grpc_max_calls_per_principal;
  calls.first_message_timeout = cfg_.server.grpc_first_message_timeout;
  calls.session_call_threads = std::max(4, cfg_.server.workers);
  service_ = std::make_unique<PredictionGrpcService>(*logic_, metrics_, security_, streams, calls);
  grpc::ServerBuilder builder;
  LOCOMEM_RETURN_IF_ERROR(security_->AddListeningPort(builder, cfg_.server.listen, &grpc_port_));
  builder.RegisterService(service_.get());
  decision_service_ = std::make_unique<DecisionGrpcService>(decision_access_, metrics_, security_);
  builder.RegisterService(decision_service_.get());
  // Threads of the sync server (handlers and pollers) are capped: past the
  // cap a new call is refused with RESOURCE_EXHAUSTED instead of taking a
  // thread, and a connection may hold at most max_concurrent_streams calls.
  grpc::ResourceQuota quota("locomem-prediction");
  quota.SetMaxThreads(cfg_.server.grpc_max_threads);
  builder.SetResourceQuota(quota);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, cfg_.server.grpc_max_concurrent_streams);
  // Without the probe the windows stay at HTTP/2's 64 KiB: 20 tokenless 31 MB
  // calls grew the server by 11-16 MiB with it, under 1 MiB without.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_BDP_PROBE, cfg_.server.grpc_bdp_probe ? 1 : 0);
  // gRPC sets SO_REUSEPORT by default: a second process could bind the same port.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, cfg_.server.reuse_port ? 1 : 0);
  builder.SetMaxReceiveMessageSize(static_cast<int>(cfg_.server.max_receive_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(cfg_.server.max_receive_bytes));
  // A unary handler's thread is busy for a whole prediction (it runs the
  // event or waits for it; streams hold one for their lifetime). gRPC's sync
  // server lets at most MAX_POLLERS threads wait idle and starts a new one
  // whenever none does: with its default of 2, a server at 250 events/s
  // created and destroyed ~90 threads a second (clone, stack faults).
  // Letting up to 2x workers threads wait idle keeps them for the next calls.
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MIN_POLLERS, 2);
  builder.SetSyncServerOption(grpc::ServerBuilder::SyncServerOption::MAX_POLLERS,
                              std::max(4, 2 * cfg_.server.workers));
  // Gateways keep streams open for hours: accept their keepalive pings.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10000);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  server_ = builder.BuildAndStart();
  if (!server_ || grpc_port_ == 0) return Unavailable("cannot listen for gRPC on " + cfg_.server.listen);
  SetServing(false);
  return Status::Ok();
}

void App::OnMemoryReachable(bool reachable) {
  metrics_.SetMemoryReachable(reachable);
  // Once serving, a lost memory store degrades predictions instead of
  // withdrawing the instance: every replica shares the store, and NoMem answers
  // are better for the wearer than none.
  if (reachable && !serving_.load() && !draining_.load()) SetServing(true);
}

void App::SetServing(bool serving) {
  std::lock_guard lock(health_mu_);
  serving_.store(serving);
  PublishHealthLocked();
}

void App::PublishHealthLocked() {
  if (!server_) return;
  auto* health = server_->GetHealthCheckService();
  if (health == nullptr) return;
  const bool serving = serving_.load() && !overloaded_.load();
  health->SetServingStatus("", serving);
  health->SetServingStatus(kServiceName, serving);
}

void App::WatchLoad() {
  // Readiness follows the oldest waiting event: a load balancer stops
  // sending new calls while this instance cannot start them in time.
  constexpr auto kPeriod = std::chrono::milliseconds(50);
  // Under sustained overload readiness changes every few periods: the log
  // says the state at most every 10 s, with the changes since, and always
  // ends on the state in force.
  constexpr auto kLogEvery = std::chrono::seconds(10);
  bool logged = false;  // the state the log last stated
  int changes = 0;      // since then
  auto last_log = std::chrono::steady_clock::now() - kLogEvery;
  std::unique_lock stop_lock(stop_mu_);
  while (!stop_cv_.wait_for(stop_lock, kPeriod, [&] { return stop_watching_; })) {
    const bool overloaded = logic_->Overloaded();
    if (overloaded != overloaded_.load()) {
      std::lock_guard lock(health_mu_);
      overloaded_.store(overloaded);
      metrics_.SetOverloaded(overloaded);
      PublishHealthLocked();
      ++changes;
    }
    const auto now = std::chrono::steady_clock::now();
    if (overloaded == logged || now - last_log < kLogEvery) continue;
    spdlog::warn("{} ({} readiness changes since the last such line)",
                 overloaded
                     ? "overloaded: an admitted event waits past its decision budget; health NOT_SERVING"
                     : "no longer overloaded: health follows memory reachability again",
                 changes);
    logged = overloaded;
    changes = 0;
    last_log = now;
  }
}

HealthView App::Health() const {
  HealthView h;
  h.serving = serving_.load();
  h.overloaded = overloaded_.load();
  h.draining = draining_.load();
  h.memory_reachable = memory_ && memory_->reachable();
  h.memory_remote = memory_ && memory_->remote();
  return h;
}

void App::Shutdown() {
  std::call_once(shutdown_once_, [this] {
    if (!server_ && !gateway_ && !logic_) return;
    spdlog::info("shutting down: draining for up to {} ms", cfg_.server.drain_timeout.count());
    draining_.store(true);
    SetServing(false);
    {
      std::lock_guard lock(stop_mu_);
      stop_watching_ = true;
    }
    stop_cv_.notify_all();
    if (health_thread_.joinable()) health_thread_.join();
    if (gateway_) gateway_->Stop();
    if (server_) {
      server_->Shutdown(std::chrono::system_clock::now() + cfg_.server.drain_timeout);
      server_->Wait();
    }
    if (logic_) logic_->Shutdown();
    // Reverse order of construction: everything below borrows from what follows.
    gateway_.reset();
    server_.reset();
    service_.reset();
    decision_service_.reset();
    decision_access_.reset();
    security_.reset();
    logic_.reset();
    memory_.reset();
    spdlog::info("shutdown complete");
  });
}

}  // namespace locomem::prediction
