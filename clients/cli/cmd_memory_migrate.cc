// `locomem memory migrate`: copies a site's long-term memory between
// systems of record (locomem/memory/ltm_migrate.h), idempotently, and
// verifies the copy.
//
//   locomem memory migrate --from sqlite:/var/lib/locomem/memory.db
//                          --to postgres:'host=db dbname=locomem user=locomem sslmode=verify-full'
//
// Registered by the `memory` subcommand (cmd_memory.cc).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "locomem/memory/ltm_migrate.h"
#include "locomem/memory/postgres_records.h"

namespace locomem::cli {
namespace {

struct MigrateArgs {
  std::string from;
  std::string to;
  std::size_t batch = 500;
};

constexpr const char* kFooter = R"(
Copies every LTM event (embeddings, frame sets, labels, importance state and
access counts exactly as stored) and every version of every fitted model from
--from into --to. Each store is named by its kind and location:
  sqlite:PATH      a SQLite LTM file (the memory service using it must be stopped)
  postgres:DSN     a PostgreSQL database; DSN is a libpq connection string or URI,
                   e.g. 'host=db dbname=locomem user=locomem sslmode=verify-full
                   sslrootcert=/etc/locomem/pg-ca.pem passfile=/run/secrets/pgpass'
                   (postgres: alone uses the environment variable LOCOMEM_PG_DSN)
The target's schema is created or migrated first. Events whose id the target
already holds, and model versions it already holds, are skipped: running the
command again copies nothing new, and an interrupted copy is finished by
running it again. Progress is printed after each batch (one transaction each).

Then both sides are read again and compared per namespace: the number of
events and a SHA-256 checksum over all their stored fields; models by
namespace, kind, version and id. Exit status 0 only when everything matches;
1 when the copy failed or the verification found a difference (for example,
events written to the target by a running service).)";

Result<std::unique_ptr<memory::LtmRecords>> OpenStore(const std::string& spec, bool must_exist,
                                                      const config::Environment& env) {
  const auto colon = spec.find(':');
  const std::string kind = colon == std::string::npos ? "" : spec.substr(0, colon);
  const std::string where = colon == std::string::npos ? "" : spec.substr(colon + 1);
  memory::LtmConfig config;
  if (kind == "sqlite") {
    if (where.empty()) return InvalidArgument("'" + spec + "': sqlite: needs a file path");
    if (must_exist && !std::filesystem::exists(where))
      return NotFound("no SQLite LTM file at '" + where + "'");
    return memory::OpenSqliteRecords(where, config);
  }
  if (kind == "postgres") {
    config.postgres.dsn = where;
    if (config.postgres.dsn.empty())
      LOCOMEM_RETURN_IF_ERROR(env.Override("LOCOMEM_PG_DSN", &config.postgres.dsn));
    if (config.postgres.dsn.empty()) {
      return InvalidArgument("'postgres:' names no DSN and LOCOMEM_PG_DSN is not set");
    }
    return memory::OpenPostgresRecords(config.postgres);
  }
  return InvalidArgument("'" + spec + "' is not sqlite:PATH or postgres:DSN");
}

int RunMigrate(const MigrateArgs& a, const config::Environment& env) {
  auto fail = [](const Status& s) {
    std::fprintf(stderr, "locomem memory migrate: %s\n", s.ToString().c_str());
    return 1;
  };
  auto from = OpenStore(a.from, true, env);
  if (!from.ok()) return fail(from.status().WithContext("--from"));
  auto to = OpenStore(a.to, false, env);
  if (!to.ok()) return fail(to.status().WithContext("--to"));
  std::printf("migrating %s -> %s\n", (*from)->name().c_str(), (*to)->name().c_str());
  std::fflush(stdout);
  auto report = memory::MigrateLtm(
      **from, **to,
      [](std::int64_t done, std::int64_t total) {
        std::printf("events: %lld / %lld\n", static_cast<long long>(done), static_cast<long long>(total));
        std::fflush(stdout);
      },
      a.batch);
  if (!report.ok()) return fail(report.status().WithContext("copy stopped (run again to finish)"));
  std::printf(
      "events copied %lld, already present %lld; models copied %lld, already present %lld\n",
      static_cast<long long>(report->events_copied), static_cast<long long>(report->events_already_present),
      static_cast<long long>(report->models_copied), static_cast<long long>(report->models_already_present));
  for (const auto& c : report->namespaces) {
    std::printf("namespace %s: source %lld events %.12s, target %lld events %.12s: %s\n", c.ns.c_str(),
                static_cast<long long>(c.source.events), c.source.checksum.c_str(),
                static_cast<long long>(c.target.events), c.target.checksum.c_str(),
                c.same() ? "same" : "DIFFERENT");
  }
  for (const auto& m : report->model_mismatches) std::printf("model %s\n", m.c_str());
  if (!report->verified()) {
    std::fprintf(stderr, "locomem memory migrate: verification failed: the target differs from the source\n");
    return 1;
  }
  std::printf("verified: every namespace and model is the same in the target\n");
  return 0;
}

}  // namespace

void AddMemoryMigrateCommand(CLI::App& memory_app, int& exit_code, const config::Environment& env) {
  auto args = std::make_shared<MigrateArgs>();
  CLI::App* cmd = memory_app.add_subcommand(
      "migrate", "Copy a site's LTM between stores (sqlite:PATH, postgres:DSN) idempotently and verify it");
  cmd->add_option("--from", args->from, "source store: sqlite:PATH or postgres:DSN")->required();
  cmd->add_option("--to", args->to, "target store: sqlite:PATH or postgres:DSN")->required();
  cmd->add_option("--batch", args->batch, "events per target transaction")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->footer(kFooter);
  cmd->callback([args, &exit_code, &env] { exit_code = RunMigrate(*args, env); });
}

}  // namespace locomem::cli
