// LtmStore retrieval (docs/METHOD.md: candidates, union, composite ranking,
// reinforcement) and maintenance (decay + prune).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "locomem/frame_set.h"
#include "locomem/memory/ltm_store.h"
#include "ltm_write_request.h"

namespace locomem::memory {
namespace {

struct Candidate {
  std::int64_t row = 0;
  double text = 0.0;   // 0 when not among the text candidates (docs/METHOD.md)
  double image = 0.0;  // 0 when not among the image candidates
};

// The "now" of a namespace when the caller names no time: its newest event's
// capture time (a replayed recording keeps its own clock), but never later
// than the wall clock, so that one event stamped in the future cannot age
// every other event of the namespace (decay, pruning).
double NamespaceNow(const std::optional<double>& newest) {
  const double wall =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  return std::min(newest.value_or(0.0), wall);
}

}  // namespace

Result<std::vector<LtmHit>> LtmStore::Query(const LtmQuery& query) {
  if (!std::isfinite(query.discrepancy) || query.discrepancy < 0.0 || query.discrepancy > 1.0) {
    return InvalidArgument("discrepancy must be in [0, 1], got " + std::to_string(query.discrepancy));
  }
  if (query.top_k < 0 || query.top_k > config_.max_top_k) {
    return InvalidArgument("top_k must be in [0, " + std::to_string(config_.max_top_k) + "], got " +
                           std::to_string(query.top_k));
  }
  if (!std::isfinite(query.as_of)) return InvalidArgument("as_of is not a finite number");
  LOCOMEM_RETURN_IF_ERROR(ValidateFrameSet(query.frame_set, "frame_set"));
  const int k = query.top_k == 0 ? config_.default_top_k : query.top_k;
  const std::string ns_name = query.ns.empty() ? std::string(kDefaultNamespace) : query.ns;
  const auto candidates_per_collection =
      static_cast<std::size_t>(config_.candidate_multiplier) * static_cast<std::size_t>(k);

  std::vector<LtmHit> hits;
  double as_of = query.as_of;
  {
    std::shared_lock lock(state_mu_);
    LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
    auto nit = namespaces_.find(ns_name);
    if (nit == namespaces_.end()) {
      // Still validate the vectors so that a malformed query is never "OK".
      if (auto r = NormalizeL2(query.text_embedding, "text_embedding"); !r.ok()) return r.status();
      if (auto r = NormalizeL2(query.image_embedding, "image_embedding"); !r.ok()) return r.status();
      return hits;
    }
    const Namespace& ns = nit->second;
    if (static_cast<int>(query.text_embedding.size()) != ns.text_dim ||
        static_cast<int>(query.image_embedding.size()) != ns.image_dim) {
      return InvalidArgument("namespace '" + ns_name + "' holds " + std::to_string(ns.text_dim) +
                             "-d text and " + std::to_string(ns.image_dim) +
                             "-d image embeddings, the query has " +
                             std::to_string(query.text_embedding.size()) + "-d and " +
                             std::to_string(query.image_embedding.size()) + "-d");
    }
    // At discrepancy 1 the text similarity has no weight (docs/METHOD.md):
    // its candidates could only enter with similarity 0, so the text index
    // is not searched (place recall asks this on every event).
    std::vector<IndexHit> text_hits;
    if (query.discrepancy < 1.0) {
      LOCOMEM_ASSIGN_OR_RETURN(text_hits, ns.text->Search(query.text_embedding, candidates_per_collection));
    }
    // With a frame set the image index only proposes candidates (a wider
    // pool); their set similarity decides which are the image candidates.
    const bool rerank = !query.frame_set.empty();
    const FrameCodes query_frames(query.frame_set);
    const std::size_t image_pool =
        rerank ? std::max(candidates_per_collection, static_cast<std::size_t>(config_.frame_rerank_pool))
               : candidates_per_collection;
    LOCOMEM_ASSIGN_OR_RETURN(auto image_hits, ns.image->Search(query.image_embedding, image_pool));
    if (rerank) {
      for (auto& h : image_hits) {
        // A candidate without a comparable frame set scores 0: its pooled
        // cosine is on another scale and must not outrank set similarities.
        const Row& r = rows_.at(h.label);
        h.similarity = r.frames.frame_length() * kFrameSetFrames == query.frame_set.size()
                           ? r.frames.SimilarityTo(query_frames)
                           : 0.0;
      }
      std::sort(image_hits.begin(), image_hits.end(), [](const auto& a, const auto& b) {
        if (a.similarity != b.similarity) return a.similarity > b.similarity;
        return a.label < b.label;
      });
      if (image_hits.size() > candidates_per_collection) image_hits.resize(candidates_per_collection);
    }
    if (as_of == 0.0) as_of = NamespaceNow(ns.newest);

    std::unordered_map<std::int64_t, Candidate> union_;
    for (const auto& h : text_hits) union_[h.label] = {h.label, h.similarity, 0.0};
    for (const auto& h : image_hits) {
      auto& c = union_[h.label];
      c.row = h.label;
      c.image = h.similarity;
    }
    hits.reserve(union_.size());
    for (auto& [row, c] : union_) {
      const Row& r = rows_.at(row);
      // (Not when only the frames rank, d = 1: a candidate the image index
      // did not propose would not rank anyway, and place recall runs on
      // every event.)
      if (rerank && c.image == 0.0 && query.discrepancy < 1.0 &&
          r.frames.frame_length() * kFrameSetFrames == query.frame_set.size()) {
        // A text candidate outside the image candidates: its frames are at
        // hand, so it gets its real set similarity rather than 0.
        c.image = r.frames.SimilarityTo(query_frames);
      }
      LtmHit hit;
      hit.text_similarity = c.text;
      hit.image_similarity = c.image;
      hit.similarity = BlendSimilarity(c.text, c.image, query.discrepancy);
      const double importance =
          DecayedImportance(config_, r.event.category, r.base_importance, r.event.last_reinforced, as_of);
      hit.penalty = Penalty(config_, r.event.scores, r.event.category);
      hit.composite = Composite(config_, hit.similarity, importance, r.event.scores.confidence, hit.penalty);
      hit.event = r.event;
      hit.event.importance = importance;
      hits.push_back(std::move(hit));
    }
    // Rank by composite; ties broken by id so results are deterministic.
    std::vector<std::size_t> order(hits.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      if (hits[a].composite != hits[b].composite) return hits[a].composite > hits[b].composite;
      return hits[a].event.id < hits[b].event.id;
    });
    std::vector<LtmHit> ranked;
    const std::size_t top = std::min(order.size(), static_cast<std::size_t>(k));
    for (std::size_t i = 0; i < top; ++i) ranked.push_back(std::move(hits[order[i]]));
    hits = std::move(ranked);
  }
  if (!query.reinforce || hits.empty()) return hits;

  // Reinforcement: count the access of every returned event; past the
  // threshold, boost the (decayed) importance and rebase decay at as_of.
  // The new values are applied in memory under the exclusive lock and queued
  // for the group commit in the same critical section (so the database sees
  // them in the order memory did); the query returns once they are durable.
  // Readers are not blocked while the commit waits for the disk.
  WriteRequest request;
  {
    std::unique_lock lock(state_mu_);
    LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
    for (auto& hit : hits) {
      auto idit = ids_.find(hit.event.id);
      if (idit == ids_.end()) continue;  // deleted between the search and now
      Row& r = rows_.at(idit->second);
      AccessWrite u{idit->second, r.event.access_count + 1, r.base_importance, r.event.last_reinforced,
                    r.event.importance};
      const bool boosted = ShouldReinforce(config_, u.access_count);
      if (boosted) {
        const double current =
            DecayedImportance(config_, r.event.category, r.base_importance, r.event.last_reinforced, as_of);
        u.base = ReinforcedImportance(config_, r.event.category, current);
        u.last_reinforced = std::max(r.event.last_reinforced, as_of);
        u.importance = u.base;
      }
      r.event.access_count = u.access_count;
      r.base_importance = u.base;
      r.event.last_reinforced = u.last_reinforced;
      r.event.importance = u.importance;
      hit.event.access_count = u.access_count;
      hit.event.last_reinforced = u.last_reinforced;
      if (boosted) hit.event.importance = u.base;
      request.access.push_back(u);
    }
    if (request.access.empty()) return hits;
    for (const auto& u : request.access) ++inflight_access_[u.row];
    std::lock_guard commit(commit_mu_);
    commit_queue_.push_back(&request);
  }
  AwaitCommit(request);
  {
    std::unique_lock lock(state_mu_);
    for (const auto& u : request.access) {
      auto it = inflight_access_.find(u.row);
      if (it != inflight_access_.end() && --it->second <= 0) inflight_access_.erase(it);
    }
  }
  // A retrieval whose reinforcement cannot be written (disk full, read-only
  // database) still answers: reads go on during a disk fault. The counts stay
  // applied in memory and are lost at restart; the fault itself shows in every
  // write, which fails with its code (docs/RELIABILITY.md).
  return hits;
}

Result<MaintenanceReport> LtmStore::Maintain(std::optional<double> as_of, const std::string& ns) {
  if (as_of && !std::isfinite(*as_of)) return InvalidArgument("as_of is not a finite number");
  std::unique_lock lock(state_mu_);
  LOCOMEM_RETURN_IF_ERROR(CheckOpenLocked());
  if (!ns.empty() && namespaces_.count(ns) == 0) return NotFound("no LTM namespace '" + ns + "'");

  MaintenanceReport report;
  std::vector<std::pair<std::int64_t, double>> decayed;  // row, new importance
  std::vector<std::int64_t> pruned;
  for (const auto& [name, space] : namespaces_) {
    if (!ns.empty() && name != ns) continue;
    if (!space.newest) continue;
    const double t = as_of ? *as_of : NamespaceNow(space.newest);
    for (std::int64_t row : space.rows) {
      const Row& r = rows_.at(row);
      const double current =
          DecayedImportance(config_, r.event.category, r.base_importance, r.event.last_reinforced, t);
      if (ShouldPrune(config_, r.event.category, current)) {
        pruned.push_back(row);
      } else if (current != r.event.importance) {
        decayed.emplace_back(row, current);
      }
    }
  }
  if (decayed.empty() && pruned.empty()) return report;
  {
    std::lock_guard db_lock(db_mu_);
    LOCOMEM_RETURN_IF_ERROR(records_->ApplyMaintenance(decayed, pruned));
  }
  for (const auto& [row, importance] : decayed) rows_.at(row).event.importance = importance;
  for (std::int64_t row : pruned) RemoveRowLocked(row);
  report.decayed = static_cast<std::int64_t>(decayed.size());
  report.pruned = static_cast<std::int64_t>(pruned.size());
  return report;
}

Result<LtmStore::DueMaintenance> LtmStore::MaintainDue(double min_interval_seconds) {
  DueMaintenance due;
  for (const std::string& name : Namespaces()) {
    Result<bool> claimed = false;
    {
      std::lock_guard db_lock(db_mu_);
      claimed = records_->BeginMaintenance(name, min_interval_seconds);
    }
    if (!claimed.ok()) return claimed.status().WithContext("claiming the maintenance of '" + name + "'");
    if (!*claimed) {
      due.skipped.push_back(name);
      continue;
    }
    auto report = Maintain(std::nullopt, name);
    {
      std::lock_guard db_lock(db_mu_);
      records_->EndMaintenance(name);
    }
    if (!report.ok()) return report.status();
    due.report.decayed += report->decayed;
    due.report.pruned += report->pruned;
    due.ran.push_back(name);
  }
  return due;
}

}  // namespace locomem::memory
