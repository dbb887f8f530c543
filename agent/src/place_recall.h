// Internal: the two long-term memory reads of an event, place recall (what
// happened where the frames looked like these) and the refinement's
// retrieval, shared by the pipeline and the fusion fit so that both read
// memory the same way.
#pragma once

#include <algorithm>
#include <string>
#include <vector>

#include "locomem/types.h"

namespace locomem::agent {

/// The store ranks by composite score, so ask for three times as many hits
/// (at most 100), by the frames alone, reinforcing nothing.
inline LtmQuery PlaceRecallQuery(const std::string& ns, const std::vector<float>& text_emb,
                                 const std::vector<float>& image_emb, const std::vector<float>& frame_set,
                                 double timestamp, int top_k) {
  LtmQuery q;
  q.ns = ns;
  q.text_embedding = text_emb;
  q.image_embedding = image_emb;
  q.frame_set = frame_set;
  q.discrepancy = 1.0;  // rank by the frames alone
  q.top_k = std::min(100, 3 * top_k);
  q.as_of = timestamp;
  q.reinforce = false;
  return q;
}

/// The refinement's retrieval: text and image blended by the event's
/// discrepancy, the method's top k.
inline LtmQuery RetrievalQuery(const std::string& ns, const std::vector<float>& text_emb,
                               const std::vector<float>& image_emb, const std::vector<float>& frame_set,
                               double discrepancy, int top_k, double timestamp, bool reinforce) {
  LtmQuery q;
  q.ns = ns;
  q.text_embedding = text_emb;
  q.image_embedding = image_emb;
  q.frame_set = frame_set;
  q.discrepancy = discrepancy;
  q.top_k = top_k;
  q.as_of = timestamp;
  q.reinforce = reinforce;
  return q;
}

/// Keeps the `top_k` best hits by set similarity of the frames, best first.
inline void KeepBestPlaces(std::vector<LtmHit>& hits, int top_k) {
  std::stable_sort(hits.begin(), hits.end(),
                   [](const LtmHit& a, const LtmHit& b) { return a.image_similarity > b.image_similarity; });
  if (hits.size() > static_cast<std::size_t>(top_k)) hits.resize(static_cast<std::size_t>(top_k));
}

}  // namespace locomem::agent
