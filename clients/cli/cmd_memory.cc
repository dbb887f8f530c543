// `locomem memory ...`: administration of STM/LTM, against the memory service
// (--target HOST:PORT, over RemoteMemory) or a database file (--db PATH,
// EmbeddedMemory in this process). Every subcommand prints what it did and
// exits non-zero with the error's code name and message on failure.
//
//   locomem memory --target 127.0.0.1:50061 stats [--namespace NS]
//   locomem memory --db memory.db show ev-0123
//   locomem memory --db memory.db label ev-0123 "Stair Descension"
//   locomem memory --target ... maintain --as-of 1765674000
//   locomem memory --db memory.db model show [--ns site-a] [--kind fusion]
//   locomem memory migrate --from sqlite:memory.db --to postgres:DSN (cmd_memory_migrate.cc)
#include <cstdio>
#include <ctime>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "locomem/memory/ltm_store.h"
#include "locomem/modes.h"
#include "memory_link.h"

namespace locomem::cli {
namespace {

int Fail(const Status& s) {
  std::fprintf(stderr, "locomem memory: %s\n", s.ToString().c_str());
  return 1;
}

void PrintEvent(const LtmEvent& e) {
  std::printf("id:              %s\n", e.id.c_str());
  std::printf("namespace:       %s\n", e.ns.c_str());
  std::printf("session:         %s\n", e.session_id.c_str());
  std::printf("mode:            %s\n", std::string(ModeName(e.mode)).c_str());
  std::printf("confirmed mode:  %s\n",
              e.confirmed_mode ? std::string(ModeName(*e.confirmed_mode)).c_str() : "-");
  std::printf("category:        %s\n",
              e.category == LtmCategory::kSafetyCritical ? "safety_critical" : "routine");
  std::printf("timestamp:       %.3f\n", e.timestamp);
  std::printf("importance:      %.6f (last reinforced %.3f, %lld accesses)\n", e.importance,
              e.last_reinforced, static_cast<long long>(e.access_count));
  std::printf("scores:          confidence %.3f  vagueness %.3f  discrepancy %.3f  importance %.3f\n",
              e.scores.confidence, e.scores.vagueness, e.scores.discrepancy, e.scores.importance);
  std::printf("command:         %s\n", e.command.c_str());
  std::printf("summary:         %s\n", e.summary.c_str());
  std::printf("embeddings:      text %zu-d, image %zu-d\n", e.text_embedding.size(),
              e.image_embedding.size());
}

/// "2026-12-24T20:51:02Z" for Unix seconds.
std::string UtcTime(double seconds) {
  const std::time_t t = static_cast<std::time_t>(seconds);
  std::tm tm{};
  if (gmtime_r(&t, &tm) == nullptr) return "-";
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void PrintModel(const StoredModel& m) {
  std::printf("id:              %s\n", m.id.c_str());
  std::printf("namespace:       %s\n", m.ns.c_str());
  std::printf("kind:            %s\n", std::string(ModelKindName(m.kind)).c_str());
  std::printf("version:         %lld\n", static_cast<long long>(m.version));
  std::printf("created at:      %s (%.3f)\n", UtcTime(m.created_at).c_str(), m.created_at);
  std::printf("description:     %s\n", m.description.empty() ? "-" : m.description.c_str());
  // The body is the model's own JSON, shown indented in its own key order.
  const auto json = nlohmann::ordered_json::parse(m.body, nullptr, /*allow_exceptions=*/false);
  if (json.is_discarded()) {
    std::printf("body (%zu bytes, not JSON):\n%s\n", m.body.size(), m.body.c_str());
  } else {
    std::printf("body (%zu bytes):\n%s\n", m.body.size(), json.dump(2).c_str());
  }
}

/// Runs `body` against the opened backend; stores its exit code.
template <typename F>
void Run(const MemoryOptions& o, int& exit_code, F&& body) {
  auto backend = OpenMemory(o);
  if (!backend.ok()) {
    exit_code = Fail(backend.status());
    return;
  }
  exit_code = body(**backend);
}

}  // namespace

void AddMemoryCommand(CLI::App& app, int& exit_code, const config::Environment& env) {
  auto options = std::make_shared<MemoryOptions>();
  CLI::App* memory_app = app.add_subcommand("memory", "Inspect and administer short- and long-term memory");
  memory_app->require_subcommand(1);
  AddMemoryOptions(memory_app, options.get(), env);

  auto add = [&](const char* name, const char* help) {
    CLI::App* sub = memory_app->add_subcommand(name, help);
    sub->fallthrough();  // --target/--db may also follow the subcommand
    return sub;
  };

  auto ns = std::make_shared<std::string>();
  CLI::App* stats = add("stats", "LTM statistics per namespace");
  stats->add_option("--namespace", *ns, "only this namespace");
  stats->callback([options, ns, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto s = m.GetLtmStats(*ns);
      if (!s.ok()) return Fail(s.status());
      std::printf("%-24s %8s %8s %8s %6s %10s\n", "namespace", "events", "safety", "labelled", "dim",
                  "mean_imp");
      for (const auto& n : *s) {
        std::printf("%-24s %8lld %8lld %8lld %6d %10.4f\n", n.ns.c_str(), static_cast<long long>(n.events),
                    static_cast<long long>(n.safety_critical), static_cast<long long>(n.labelled),
                    n.dimension, n.mean_importance);
      }
      return 0;
    });
  });

  CLI::App* sessions = add("sessions", "STM sessions (live only in the service: use --target)");
  sessions->callback([options, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto s = m.ListSessions();
      if (!s.ok()) return Fail(s.status());
      std::printf("%-32s %8s %16s\n", "session", "entries", "newest");
      for (const auto& x : *s)
        std::printf("%-32s %8d %16.3f\n", x.session_id.c_str(), x.entries, x.newest_timestamp);
      return 0;
    });
  });

  auto id = std::make_shared<std::string>();
  CLI::App* clear = add("clear-session", "Forget a worker session's STM");
  clear->add_option("session_id", *id, "session id")->required();
  clear->callback([options, id, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto existed = m.ClearSession(*id);
      if (!existed.ok()) return Fail(existed.status());
      std::printf("%s %s\n", id->c_str(), *existed ? "cleared" : "did not exist");
      return 0;
    });
  });

  CLI::App* del = add("delete", "Delete one LTM event");
  del->add_option("id", *id, "event id")->required();
  del->callback([options, id, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      Status s = m.DeleteLtmEvent(*id);
      if (!s.ok()) return Fail(s);
      std::printf("deleted %s\n", id->c_str());
      return 0;
    });
  });

  auto mode = std::make_shared<std::string>();
  CLI::App* label = add("label", "Record the confirmed mode of an LTM event (supervisor correction)");
  label->add_option("id", *id, "event id")->required();
  label->add_option("mode", *mode, "mode name, abbreviation or number 1-12")->required();
  label->callback([options, id, mode, &exit_code] {
    auto parsed = ParseModeArg(*mode);
    if (!parsed.ok()) {
      exit_code = Fail(parsed.status());
      return;
    }
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto e = m.LabelLtmEvent(*id, *parsed);
      if (!e.ok()) return Fail(e.status());
      PrintEvent(*e);
      return 0;
    });
  });

  auto as_of = std::make_shared<double>(0.0);
  CLI::App* maintain = add("maintain", "Decay and prune LTM as of a capture time");
  maintain->add_option("--as-of", *as_of, "capture time (seconds); default: newest event time per namespace");
  maintain->add_option("--namespace", *ns, "only this namespace");
  maintain->callback([options, as_of, ns, maintain, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      std::optional<double> t;
      if (maintain->count("--as-of") > 0) t = *as_of;
      auto r = m.RunMaintenance(t, *ns);
      if (!r.ok()) return Fail(r.status());
      std::printf("decayed %lld, pruned %lld\n", static_cast<long long>(r->decayed),
                  static_cast<long long>(r->pruned));
      return 0;
    });
  });

  CLI::App* show = add("show", "Print one LTM event");
  show->add_option("id", *id, "event id")->required();
  show->callback([options, id, &exit_code] {
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto e = m.GetLtmEvent(*id);
      if (!e.ok()) return Fail(e.status());
      PrintEvent(*e);
      return 0;
    });
  });

  CLI::App* model = add("model", "Fitted models stored with a namespace's LTM");
  model->require_subcommand(1);
  auto model_ns = std::make_shared<std::string>(memory::kDefaultNamespace);
  auto model_kind = std::make_shared<std::string>("fusion");
  CLI::App* model_show = model->add_subcommand("show", "Print the newest fitted model of a namespace");
  model_show->fallthrough();
  model_show->add_option("--ns,--namespace", *model_ns, "LTM namespace")->capture_default_str();
  model_show->add_option("--kind", *model_kind, "model kind")
      ->check(CLI::IsMember({"fusion"}))
      ->capture_default_str();
  model_show->callback([options, model_ns, model_kind, &exit_code] {
    const auto kind = ModelKindFromName(*model_kind);
    if (!kind) {
      exit_code = Fail(InvalidArgument("unknown model kind '" + *model_kind + "'"));
      return;
    }
    Run(*options, exit_code, [&](memory::MemoryBackend& m) {
      auto stored = m.GetModel(*model_ns, *kind);
      if (stored.status().code() == StatusCode::kNotFound) {
        std::fprintf(stderr, "locomem memory: no %s model is stored for namespace '%s' (none fitted yet)\n",
                     model_kind->c_str(), model_ns->c_str());
        return 1;
      }
      if (!stored.ok()) return Fail(stored.status());
      PrintModel(*stored);
      return 0;
    });
  });

  AddMemoryImportCommand(*memory_app, options, exit_code, env);
  AddMemoryFitCommand(*memory_app, exit_code, env);
  AddMemoryMigrateCommand(*memory_app, exit_code, env);
}

}  // namespace locomem::cli
