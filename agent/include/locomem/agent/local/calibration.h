// Site calibration: importing a labelled walk into long-term memory.
//
// A labelled walk uses the dataset format: a directory with `data.json` (a
// JSON array of {id, timestamp_start "HH:MM:SS.mmm", command, command_type
// (optional), locomotion_mode (exact mode string)}, in time order) and
// `images/<id>.jpg` (a 3x3 grid of the nine frames). Importing it stores one
// confirmed LTM event per entry (confirmed_mode = the label), embedded with
// the same embedders the pipeline uses, so that retrieval at the site finds
// the site's own ladders, stairs and obstacles.
//
// Namespace: locomem::agent::local.
// Thread safety: free functions; the memory backend and embedders must be
// usable from the calling thread (all shipped implementations are).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "locomem/agent/embedder.h"
#include "locomem/agent/event.h"
#include "locomem/agent/perception_backend.h"
#include "locomem/memory/memory_backend.h"
#include "locomem/status.h"

namespace locomem::agent::local {

/// One labelled event of a walk (frames not loaded).
struct LabelledEvent {
  std::string id;
  double timestamp = 0.0;  ///< seconds, from timestamp_start
  std::string command;
  std::string command_type;  ///< "Clear", "Vague", "Safety-Critical" or empty
  Mode mode = Mode::kLevelGround;
  std::string image_path;  ///< DIR/images/<id>.jpg
};

/// Parses "HH:MM:SS.mmm" (also "MM:SS.mmm" or plain seconds) into seconds.
/// INVALID_ARGUMENT naming the text when it is malformed.
Result<double> ParseClockTime(std::string_view text);

/// Reads DIR/data.json. NOT_FOUND when the file is missing, INVALID_ARGUMENT
/// (naming the entry index and field) when an entry is malformed or a mode
/// is not one of the 12 strings. Entries keep the file's order.
Result<std::vector<LabelledEvent>> LoadLabelledWalk(const std::string& dir);

/// Reads and decodes the frames of one event (the 3x3 grid).
Result<Event> LoadEvent(const LabelledEvent& e, const std::string& session_id);

struct ImportOptions {
  std::string ns = "default";  ///< LTM namespace to import into
  /// Import only the first `limit` entries (nullopt = all).
  std::optional<std::size_t> limit;
  /// Leave out the entries [first, second) of the walk (after `limit`), e.g.
  /// the block a cross-validation fold evaluates.
  std::optional<std::pair<std::size_t, std::size_t>> skip;
  /// Session id recorded on the events (informational).
  std::string session_id = "calibration";
  /// Events per AddLtmEvents transaction.
  std::size_t batch_size = 32;
};

struct ImportReport {
  std::size_t imported = 0;
  std::size_t safety_critical = 0;
  std::vector<std::string> ids;
};

/// The confirmed LTM event that importing `e` stores: mode = confirmed_mode =
/// the label, confidence 1, the perception's other scores, importance at
/// least 0.7, category by the label.
LtmEvent LabelledLtmEvent(const LabelledEvent& e, std::vector<float> text_embedding,
                          std::vector<float> image_embedding, std::vector<float> frame_set,
                          const Perception& perceived, const ImportOptions& opts);

/// Imports the walk: for each entry, decodes the frames, embeds the command
/// and frames, runs `backend` (the local backend; no STM, no LTM) to fill the
/// scores and summary, and stores a confirmed event (mode = confirmed_mode =
/// the label, confidence 1). All-or-nothing per batch; on error the report
/// of the batches already stored is lost and the error names the entry.
Result<ImportReport> ImportLabelledWalk(const std::string& dir, memory::MemoryBackend& memory,
                                        TextEmbedder& text, ImageEmbedder& image, PerceptionBackend& backend,
                                        const ImportOptions& opts = {});

}  // namespace locomem::agent::local
