#include "locomem/memory/ltm_migrate.h"

#include <algorithm>
#include <cstdio>
#include <set>

#include "locomem/digest.h"

namespace locomem::memory {
namespace {

void AppendField(std::string* out, std::string_view bytes) {
  // Length-prefixed, so that no two different events serialise alike.
  *out += std::to_string(bytes.size());
  *out += ':';
  out->append(bytes.data(), bytes.size());
}

void AppendNumber(std::string* out, double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  AppendField(out, buf);
}

std::string_view FloatBytes(const std::vector<float>& v) {
  return {reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float)};
}

// SHA-256 of every stored field of one event (not its row number).
std::string EventDigest(const RecordRow& r) {
  const LtmEvent& e = r.event;
  std::string s;
  AppendField(&s, e.id);
  AppendField(&s, e.ns);
  AppendField(&s, e.session_id);
  AppendNumber(&s, static_cast<double>(e.mode));
  AppendNumber(&s, e.confirmed_mode ? static_cast<double>(*e.confirmed_mode) : -1.0);
  AppendNumber(&s, static_cast<double>(e.category));
  for (double v : {e.scores.confidence, e.scores.vagueness, e.scores.discrepancy, e.scores.importance})
    AppendNumber(&s, v);
  AppendField(&s, e.command);
  AppendField(&s, e.summary);
  for (double v : {e.timestamp, r.base_importance, e.last_reinforced, e.importance}) AppendNumber(&s, v);
  AppendNumber(&s, static_cast<double>(e.access_count));
  AppendNumber(&s, static_cast<double>(e.label_source));
  AppendField(&s, FloatBytes(e.text_embedding));
  AppendField(&s, FloatBytes(e.image_embedding));
  AppendField(&s, FloatBytes(e.frame_set));
  return Sha256Hex(s);
}

}  // namespace

bool MigrationReport::verified() const {
  if (!model_mismatches.empty()) return false;
  return std::all_of(namespaces.begin(), namespaces.end(), [](const NamespaceCheck& c) { return c.same(); });
}

Result<std::map<std::string, NamespaceDigest>> DigestEvents(LtmRecords& records) {
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> per_ns;  // ns -> (id, digest)
  LOCOMEM_ASSIGN_OR_RETURN(auto names, records.Namespaces());
  for (const auto& n : names) per_ns[n.name];
  LOCOMEM_RETURN_IF_ERROR(records.ScanEvents("", true, [&](RecordRow&& r) {
    per_ns[r.event.ns].emplace_back(r.event.id, EventDigest(r));
    return Status::Ok();
  }));
  std::map<std::string, NamespaceDigest> out;
  for (auto& [ns, events] : per_ns) {
    std::sort(events.begin(), events.end());
    std::string all;
    for (const auto& [id, digest] : events) all += digest;
    out[ns] = {static_cast<std::int64_t>(events.size()), Sha256Hex(all)};
  }
  return out;
}

Result<MigrationReport> MigrateLtm(LtmRecords& from, LtmRecords& to, const MigrationProgress& progress,
                                   std::size_t batch) {
  if (batch == 0) return InvalidArgument("migration batch size must be >= 1");
  MigrationReport report;
  LOCOMEM_ASSIGN_OR_RETURN(auto source, DigestEvents(from));
  std::int64_t total = 0;
  for (const auto& [ns, d] : source) total += d.events;

  std::vector<RecordRow> pending;
  std::int64_t done = 0;
  auto flush = [&]() -> Status {
    if (pending.empty()) return Status::Ok();
    LOCOMEM_ASSIGN_OR_RETURN(std::int64_t inserted, to.ImportEvents(pending));
    report.events_copied += inserted;
    report.events_already_present += static_cast<std::int64_t>(pending.size()) - inserted;
    done += static_cast<std::int64_t>(pending.size());
    pending.clear();
    if (progress) progress(done, total);
    return Status::Ok();
  };
  LOCOMEM_RETURN_IF_ERROR(from.ScanEvents("", true, [&](RecordRow&& r) -> Status {
    pending.push_back(std::move(r));
    return pending.size() >= batch ? flush() : Status::Ok();
  }));
  LOCOMEM_RETURN_IF_ERROR(flush());
  if (total == 0 && progress) progress(0, 0);

  LOCOMEM_ASSIGN_OR_RETURN(auto models, from.AllModels());
  for (const StoredModel& m : models) {
    LOCOMEM_ASSIGN_OR_RETURN(bool inserted, to.ImportModel(m));
    ++(inserted ? report.models_copied : report.models_already_present);
  }

  // Verify: both sides read again.
  LOCOMEM_ASSIGN_OR_RETURN(source, DigestEvents(from));
  LOCOMEM_ASSIGN_OR_RETURN(auto target, DigestEvents(to));
  std::set<std::string> names;
  for (const auto& [ns, d] : source) names.insert(ns);
  for (const auto& [ns, d] : target) names.insert(ns);
  for (const auto& ns : names) {
    NamespaceCheck c;
    c.ns = ns;
    if (auto it = source.find(ns); it != source.end()) c.source = it->second;
    if (auto it = target.find(ns); it != target.end()) c.target = it->second;
    report.namespaces.push_back(std::move(c));
  }
  LOCOMEM_ASSIGN_OR_RETURN(auto target_models, to.AllModels());
  std::map<std::tuple<std::string, int, std::int64_t>, const StoredModel*> by_key;
  for (const auto& m : target_models) by_key[{m.ns, static_cast<int>(m.kind), m.version}] = &m;
  for (const auto& m : models) {
    const std::string key =
        m.ns + "/" + std::string(ModelKindName(m.kind)) + "/v" + std::to_string(m.version);
    auto it = by_key.find({m.ns, static_cast<int>(m.kind), m.version});
    if (it == by_key.end()) {
      report.model_mismatches.push_back(key + ": missing in the target");
    } else if (it->second->id != m.id || it->second->body != m.body) {
      report.model_mismatches.push_back(key + ": the target holds another model (" + it->second->id + ")");
    }
  }
  return report;
}

}  // namespace locomem::memory
