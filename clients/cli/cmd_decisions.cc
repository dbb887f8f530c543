// `locomem decisions ...`: the decision records of an LTM database file, or
// of a PostgreSQL LTM database with --postgres DSN in place of --db
// (docs/DECISIONS.md), read without taking the store's lock, so a running
// locomem-prediction or locomem-memory may keep writing.
//
//   locomem decisions --db ltm.db list [--namespace NS] [--session S] [--from T] [--to T]
//                                      [--mode M] [--needs-confirmation true|false]
//                                      [--limit N] [--page-token TOKEN]
//   locomem decisions --db ltm.db show EVENT_ID [--namespace NS]
//   locomem decisions --db ltm.db export --format jsonl|csv [--namespace NS] [--session S] ...
//   locomem decisions --db ltm.db verify [--namespace NS]
//   locomem decisions --db ltm.db inputs EVENT_ID --out DIR [--namespace NS]
//   locomem decisions --db ltm.db prune-inputs [--retention-days D] [--max-mb M]
//   locomem decisions --db ltm.db report --session S [--from T] [--to T] --out DIR
//                                        (cmd_decisions_report.cc)
//   locomem decisions --db ltm.db replay [EVENT_ID] [--session S] [--config FILE] ...
//                                        (cmd_decisions_replay.cc)
//
// Exit codes: 0 done; 1 an error (its code name and message on stderr);
// 3 `verify` found a broken chain (the first broken link on stdout), or
// `inputs` found kept bytes that do not match their record's hashes.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "commands.h"
#include "locomem/digest.h"
#include "locomem/memory/decision_feedback.h"
#include "locomem/memory/decision_inputs.h"
#include "locomem/memory/decision_log.h"

namespace locomem::cli {
namespace {

constexpr int kBrokenChain = 3;

/// The filters of list and export.
struct FilterFlags {
  std::optional<std::string> session;
  std::optional<double> from;
  std::optional<double> to;
  std::optional<std::string> mode;
  std::optional<bool> needs_confirmation;
};

Status WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) return Unavailable("cannot write '" + path + "'");
  return Status::Ok();
}

int Fail(const Status& s) {
  std::fprintf(stderr, "locomem decisions: %s\n", s.ToString().c_str());
  return 1;
}

void AddFilters(CLI::App* sub, FilterFlags& f) {
  sub->add_option("--session", f.session, "only this worker session");
  sub->add_option("--from", f.from, "capture time (seconds), inclusive");
  sub->add_option("--to", f.to, "capture time (seconds), exclusive");
  sub->add_option("--mode", f.mode, "final mode: name, abbreviation or number 1-12");
  sub->add_option("--needs-confirmation", f.needs_confirmation, "true: only answers awaiting confirmation");
}

Result<memory::DecisionQuery> QueryOf(const DecisionsOptions& o, const FilterFlags& f) {
  memory::DecisionQuery q;
  q.ns = o.ns.empty() ? "default" : o.ns;
  q.session_id = f.session;
  q.from = f.from;
  q.to = f.to;
  if (f.mode) {
    LOCOMEM_ASSIGN_OR_RETURN(q.mode, ParseModeArg(*f.mode));
  }
  q.needs_confirmation = f.needs_confirmation;
  return q;
}

std::string Abbrev(Mode m) {
  return std::string(ModeAbbreviation(m));
}

void PrintRecord(const memory::DecisionRecord& r) {
  std::printf("event:              %s (namespace %s, seq %lld)\n", r.event_id.c_str(), r.ns.c_str(),
              static_cast<long long>(r.seq));
  std::printf("session:            %s\n", r.session_id.c_str());
  std::printf("principal:          %s\n", r.principal.empty() ? "-" : r.principal.c_str());
  std::printf("times:              capture %.3f, received %.3f, answered %.3f\n", r.capture_time,
              r.received_at, r.answered_at);
  std::printf("input:              %s: %s\n", std::string(memory::CommandInputName(r.input)).c_str(),
              r.command.c_str());
  if (!r.transcript.empty()) {
    std::printf("heard:              \"%s\" (%s, confidence %.3f)\n", r.transcript.c_str(),
                r.recognizer.c_str(), r.asr_confidence);
  }
  std::printf("grid sha256:        %s\n", r.grid_sha256.empty() ? "-" : r.grid_sha256.c_str());
  std::printf("audio sha256:       %s\n", r.audio_sha256.empty() ? "-" : r.audio_sha256.c_str());
  std::printf("condition:          %s%s%s\n", std::string(memory::DecisionConditionName(r.condition)).c_str(),
              r.refined ? ", refined" : "", r.degraded ? ", degraded" : "");
  std::printf("guard:              %s (model said %s, previous %s)\n",
              std::string(memory::GuardActionName(r.guard)).c_str(), Abbrev(r.original_mode).c_str(),
              r.previous_mode ? Abbrev(*r.previous_mode).c_str() : "-");
  std::printf("answer:             %s p=%.4f%s\n", std::string(ModeName(r.final_mode)).c_str(),
              r.final_probability, r.needs_confirmation ? ", needs confirmation" : "");
  for (const auto& v : r.revisions) {
    std::printf("revision:           %s p=%.4f at %.3f by %s\n", std::string(ModeName(v.mode)).c_str(),
                v.probability, v.at, v.backend.c_str());
  }
  if (!r.evidence.empty()) {
    std::printf("evidence:           %-13s", "");
    for (Mode m : kAllModes) std::printf(" %5s", Abbrev(m).c_str());
    std::printf("\n");
    for (const auto& s : r.evidence) {
      std::printf("                    %-13s", std::string(memory::EvidenceSourceName(s.source)).c_str());
      for (double p : s.p) std::printf(" %5.3f", p);
      std::printf("\n");
    }
  }
  std::printf("timings (ms):      ");
  for (const auto& t : r.timings) std::printf(" %s %.3f", t.stage.c_str(), t.ms);
  std::printf("\n");
  std::printf("versions:           backend %s, model %s, calibration %s, config %s%s%s\n", r.backend.c_str(),
              r.model_id.empty() ? "-" : r.model_id.c_str(),
              r.calibration_model_id.empty() ? "-" : r.calibration_model_id.c_str(),
              r.config_hash.empty() ? "-" : r.config_hash.c_str(), r.config_version.empty() ? "" : " ",
              r.config_version.c_str());
  std::printf("chain:              prev %s\n                    this %s\n", r.prev_sha256.c_str(),
              r.record_sha256.c_str());
}

/// One CSV field, quoted when it holds a separator, a quote or a line break.
std::string Csv(const std::string& v) {
  if (v.find_first_of(",\"\r\n") == std::string::npos) return v;
  std::string out = "\"";
  for (char c : v) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

constexpr const char* kCsvHeader =
    "namespace,seq,event_id,session_id,principal,capture_time,received_at,answered_at,input,command,"
    "transcript,"
    "asr_confidence,recognizer,grid_sha256,audio_sha256,condition,guard,original_mode,previous_mode,"
    "needs_confirmation,final_mode,final_probability,refined,degraded,revisions,backend,model_id,"
    "calibration_model_id,config_hash,config_version,prev_sha256,record_sha256";

std::string CsvRow(const memory::DecisionRecord& r) {
  std::string revisions;
  for (const auto& v : r.revisions) {
    if (!revisions.empty()) revisions += ';';
    revisions += Abbrev(v.mode) + "@" + Num(v.at);
  }
  const std::string fields[] = {r.ns,
                                std::to_string(r.seq),
                                r.event_id,
                                r.session_id,
                                r.principal,
                                Num(r.capture_time),
                                Num(r.received_at),
                                Num(r.answered_at),
                                std::string(memory::CommandInputName(r.input)),
                                r.command,
                                r.transcript,
                                Num(r.asr_confidence),
                                r.recognizer,
                                r.grid_sha256,
                                r.audio_sha256,
                                std::string(memory::DecisionConditionName(r.condition)),
                                std::string(memory::GuardActionName(r.guard)),
                                std::string(ModeName(r.original_mode)),
                                r.previous_mode ? std::string(ModeName(*r.previous_mode)) : "",
                                r.needs_confirmation ? "true" : "false",
                                std::string(ModeName(r.final_mode)),
                                Num(r.final_probability),
                                r.refined ? "true" : "false",
                                r.degraded ? "true" : "false",
                                revisions,
                                r.backend,
                                r.model_id,
                                r.calibration_model_id,
                                r.config_hash,
                                r.config_version,
                                r.prev_sha256,
                                r.record_sha256};
  std::string line;
  for (const auto& f : fields) {
    if (!line.empty()) line += ',';
    line += Csv(f);
  }
  return line;
}

template <typename F>
void Run(const DecisionsOptions& o, int& exit_code, F&& body) {
  auto log = OpenDecisionLog(o);
  if (!log.ok()) {
    exit_code = Fail(log.status());
    return;
  }
  exit_code = body(**log);
}

// `inputs` and `prune-inputs`: the grid and audio bytes kept beside records.
void AddInputsCommands(CLI::App& root, const std::shared_ptr<DecisionsOptions>& options, int& exit_code) {
  auto event_id = std::make_shared<std::string>();
  auto out_dir = std::make_shared<std::string>();
  CLI::App* inputs = root.add_subcommand(
      "inputs",
      "Write the grid and audio kept beside an event's record to a directory, checked against its hashes");
  inputs->add_option("event_id", *event_id, "event id")->required();
  inputs->add_option("--out", *out_dir, "directory to write grid.jpg (or frames.bin) and audio.bin into")
      ->required();
  inputs->callback([options, event_id, out_dir, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      const std::string ns = options->ns.empty() ? "default" : options->ns;
      auto record = log.Get(ns, *event_id);
      if (!record.ok()) return Fail(record.status());
      auto kept = log.Inputs(ns, *event_id);
      if (!kept.ok()) return Fail(kept.status());
      // Bytes that no longer match the chained record's hashes were altered.
      auto altered = [](const std::string& bytes, const std::string& sha) {
        return !(bytes.empty() && sha.empty()) && Sha256Hex(bytes) != sha;
      };
      if (altered(kept->grid, record->grid_sha256) || altered(kept->audio, record->audio_sha256)) {
        std::printf("ALTERED: the kept inputs of event %s do not match the SHA-256 in its record\n",
                    event_id->c_str());
        return kBrokenChain;
      }
      std::error_code ec;
      std::filesystem::create_directories(*out_dir, ec);
      if (ec) return Fail(InvalidArgument("--out: cannot create '" + *out_dir + "': " + ec.message()));
      // One grid image is a JPEG; nine frames are kept one after another.
      const bool jpeg = kept->grid.size() > 2 && kept->grid[0] == '\xff' && kept->grid[1] == '\xd8';
      const std::string grid_path = *out_dir + (jpeg ? "/grid.jpg" : "/frames.bin");
      if (Status w = WriteBytes(grid_path, kept->grid); !w.ok()) return Fail(w);
      std::printf("%s %zu bytes, sha256 %s\n", grid_path.c_str(), kept->grid.size(),
                  record->grid_sha256.c_str());
      if (!kept->audio.empty()) {
        const std::string audio_path = *out_dir + "/audio.bin";
        if (Status w = WriteBytes(audio_path, kept->audio); !w.ok()) return Fail(w);
        std::printf("%s %zu bytes, sha256 %s\n", audio_path.c_str(), kept->audio.size(),
                    record->audio_sha256.c_str());
      }
      return 0;
    });
  });

  auto retention = std::make_shared<memory::InputRetention>();
  auto max_mb = std::make_shared<std::int64_t>(1024);
  CLI::App* prune = root.add_subcommand(
      "prune-inputs",
      "Delete kept inputs past the retention, then the oldest beyond the size cap (records stay)");
  prune
      ->add_option("--retention-days", retention->retention_days,
                   "keep inputs this many days (0: no age limit)")
      ->check(CLI::NonNegativeNumber);
  prune->add_option("--max-mb", *max_mb, "keep at most this many MiB in all (0: no size limit)")
      ->check(CLI::NonNegativeNumber);
  prune->callback([options, retention, max_mb, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      memory::InputRetention r = *retention;
      r.max_bytes = *max_mb << 20;
      const double now =
          std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
      auto pruned = log.PruneInputs(r, now);
      if (!pruned.ok()) return Fail(pruned.status());
      std::printf(
          "pruned %lld past the retention and %lld beyond the size cap (%lld bytes); %lld kept (%lld "
          "bytes)\n",
          static_cast<long long>(pruned->by_age), static_cast<long long>(pruned->by_size),
          static_cast<long long>(pruned->bytes), static_cast<long long>(pruned->kept),
          static_cast<long long>(pruned->kept_bytes));
      return 0;
    });
  });
}

}  // namespace

Result<std::unique_ptr<memory::DecisionLog>> OpenDecisionLog(const DecisionsOptions& o) {
  if (!o.postgres.empty()) {
    memory::PostgresOptions pg;
    pg.dsn = o.postgres;
    return memory::OpenPostgresDecisionLog(pg);
  }
  if (o.db.empty())
    return InvalidArgument(
        "--db PATH (the LTM database file) or --postgres DSN (a PostgreSQL LTM database) "
        "is required");
  return memory::OpenSqliteDecisionLog(o.db);
}

void AddDecisionsCommand(CLI::App& app, int& exit_code) {
  auto options = std::make_shared<DecisionsOptions>();
  CLI::App* root =
      app.add_subcommand("decisions", "Review, export and verify the decision record of every answer");
  root->require_subcommand(1);
  CLI::Option* db = root->add_option("--db", options->db, "LTM database file (read without locking it)");
  root->add_option("--postgres", options->postgres,
                   "or the PostgreSQL LTM database: a libpq DSN or URI (a passfile keeps the password out of "
                   "the command line)")
      ->excludes(db);
  root->add_option("--namespace", options->ns,
                   "LTM namespace (default: \"default\"; verify: every namespace)");

  auto filters = std::make_shared<FilterFlags>();
  auto limit = std::make_shared<int>(50);
  auto page_token = std::make_shared<std::int64_t>(0);
  CLI::App* list = root->add_subcommand("list", "One line per record, oldest first, a page at a time");
  AddFilters(list, *filters);
  list->add_option("--limit", *limit, "records per page")->check(CLI::Range(1, 10000));
  list->add_option("--page-token", *page_token, "resume after this token (printed by the previous page)");
  list->callback([options, filters, limit, page_token, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      auto q = QueryOf(*options, *filters);
      if (!q.ok()) return Fail(q.status());
      q->limit = *limit;
      q->after_seq = *page_token;
      auto page = log.List(*q);
      if (!page.ok()) return Fail(page.status());
      std::printf("%8s %16s %-20s %-28s %-5s %6s %-12s %s\n", "seq", "capture_time", "session", "event",
                  "mode", "p", "guard", "confirm");
      for (const auto& r : page->records) {
        std::printf("%8lld %16.3f %-20s %-28s %-5s %6.3f %-12s %s\n", static_cast<long long>(r.seq),
                    r.capture_time, r.session_id.c_str(), r.event_id.c_str(), Abbrev(r.final_mode).c_str(),
                    r.final_probability, std::string(memory::GuardActionName(r.guard)).c_str(),
                    r.needs_confirmation ? "yes" : "no");
      }
      if (page->next_seq != 0)
        std::printf("next page: --page-token %lld\n", static_cast<long long>(page->next_seq));
      return 0;
    });
  });

  auto event_id = std::make_shared<std::string>();
  CLI::App* show = root->add_subcommand("show", "Every field of one event's record");
  show->add_option("event_id", *event_id, "event id")->required();
  show->callback([options, event_id, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      const std::string ns = options->ns.empty() ? "default" : options->ns;
      auto r = log.Get(ns, *event_id);
      if (!r.ok()) return Fail(r.status());
      PrintRecord(*r);
      auto feedback = log.FeedbackOf(ns, *event_id);
      if (!feedback.ok()) return Fail(feedback.status());
      for (const auto& f : *feedback) {
        std::printf("feedback:           %s, by %s at %.3f, on record seq %lld\n",
                    std::string(ModeName(f.confirmed_mode)).c_str(),
                    f.principal.empty() ? "-" : f.principal.c_str(), f.at,
                    static_cast<long long>(f.decision_seq));
      }
      return 0;
    });
  });

  auto format = std::make_shared<std::string>("jsonl");
  auto export_filters = std::make_shared<FilterFlags>();
  CLI::App* exp = root->add_subcommand("export", "Every matching record to stdout, oldest first");
  exp->add_option("--format", *format, "jsonl (the stored record with its hashes) or csv")
      ->check(CLI::IsMember({"jsonl", "csv"}));
  AddFilters(exp, *export_filters);
  exp->callback([options, format, export_filters, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      auto q = QueryOf(*options, *export_filters);
      if (!q.ok()) return Fail(q.status());
      q->limit = 1000;
      const bool csv = *format == "csv";
      if (csv) std::printf("%s\n", kCsvHeader);
      while (true) {
        auto page = log.List(*q);
        if (!page.ok()) return Fail(page.status());
        for (const auto& r : page->records) {
          std::printf("%s\n", (csv ? CsvRow(r) : memory::DecisionJsonLine(r)).c_str());
        }
        if (page->next_seq == 0) break;
        q->after_seq = page->next_seq;
      }
      return 0;
    });
  });

  CLI::App* verify =
      root->add_subcommand("verify", "Walk each namespace's hash chain; name the first broken link");
  verify->callback([options, &exit_code] {
    Run(*options, exit_code, [&](memory::DecisionLog& log) {
      auto report = log.Verify(options->ns);
      if (!report.ok()) return Fail(report.status());
      if (report->first_break) {
        const memory::ChainBreak& b = *report->first_break;
        std::printf("BROKEN: namespace %s, record seq %lld (event %s): %s\n", b.ns.c_str(),
                    static_cast<long long>(b.seq), b.event_id.c_str(), b.reason.c_str());
        std::printf("%lld records before it verified\n", static_cast<long long>(report->records));
        return kBrokenChain;
      }
      std::printf("OK: %lld records in %lld namespaces\n", static_cast<long long>(report->records),
                  static_cast<long long>(report->namespaces));
      // Keep the heads elsewhere: a later verify whose chain no longer
      // reaches them shows a deleted tail.
      for (const auto& h : report->heads) {
        std::printf("head %s seq %lld %s\n", h.ns.c_str(), static_cast<long long>(h.seq),
                    h.record_sha256.c_str());
      }
      return 0;
    });
  });

  AddInputsCommands(*root, options, exit_code);
  AddDecisionsReportCommand(*root, options, exit_code);
  AddDecisionsReplayCommand(*root, options, exit_code);
}

}  // namespace locomem::cli
