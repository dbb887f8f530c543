// The local (offline) perception backend: the embedded default.
//
// It implements PerceptionBackend without any model weights or network:
//   - command understanding from a lexicon of how workers talk (verbs,
//     directions, objects, tense, negation, "again"/"back"; content words
//     classified through WordNet, construction idioms through a phrase
//     table a site can extend), giving a distribution over the 12 modes and
//     a vagueness score;
//   - visual evidence from the nine frames with OpenCV (camera motion by
//     optical flow, pitch/brightness of the upper and lower field, repeated
//     horizontal edges such as rungs or steps, clutter in the lower field);
//   - short-term memory (the transition prior from the recent modes, e.g.
//     after climbing up a ladder the next ladder event is its descent), place
//     memory (the modes of remembered events whose frames look like these)
//     and, in Refine, the retrieved long-term memory events' vote;
//   - fusion of these sources by a fitted model (fusion_model.h): the
//     namespace's site model when one is stored, else the cold default; the
//     decision of least expected cost, and a visible conflict (needs
//     confirmation, both candidates) when the words and the scene disagree.
// The output is a full, validated Perception: calibrated mode probabilities,
// the four scores, the objects/environment fields, and a chain of thought in
// the sections the LLM prompt uses (frame analysis, command interpretation,
// discrepancy, transition safety) that names the evidence actually used.
//
// Namespace: everything lives in locomem::agent::local.
//
// Determinism: the same event, context and LTM hits give the same output.
// Thread safety: Perceive and Refine may be called concurrently from many
// threads. The only state is a small cache of the last frame analyses (so
// that Refine does not analyse an event's frames again) and a cache of the
// command words looked up in WordNet; neither ever changes an answer.
#pragma once

#include <memory>

#include "locomem/agent/local/local_backend_config.h"
#include "locomem/agent/perception_backend.h"

namespace locomem::agent::local {

/// Creates the local backend. Never fails: an invalid config value is
/// clamped to its nearest valid value (vote multipliers >= 0, analysis_side
/// in [32, 512]); a NaN or
/// out-of-range LTM floor falls back to its default; command phrases that
/// fail CheckCommandPhrases are ignored with a warning in the log. The returned backend
/// reports name() "local". The caller shares ownership; the backend holds no
/// reference to the config.
std::shared_ptr<PerceptionBackend> MakeLocalBackend(const LocalBackendConfig& cfg = {});

}  // namespace locomem::agent::local
