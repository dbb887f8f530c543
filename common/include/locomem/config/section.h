// The one configuration reader: a YAML section that knows its dotted path
// (`ltm.hnsw`), typed getters with range and enum checks, and rejection of
// unknown keys, all reporting errors in one format:
//
//   config: unknown key 'ltm.hnsw.mm' (known: m, ef_construction, ef_search) at memory.yaml:12:5
//   config: 'ltm.hnsw.m' must be an integer in [2, 256], got 'x' at memory.yaml:12:8
//
// A getter leaves its output unchanged when the key is absent or null (the
// default stays), so a parser is a list of getters over a struct holding the
// defaults. yaml-cpp throws on misuse; these functions never do.
//
// Every getter also binds its key to the field in an optional Recorder, which
// prints the effective configuration (after environment overrides and flags
// were applied to the same struct) for `--print-config`.
//
// Typical parser:
//   Status ParseHnsw(const config::Section& s, HnswParams* h) {
//     LOCOMEM_RETURN_IF_ERROR(s.CheckKeys({"m", "ef_construction"}));
//     LOCOMEM_RETURN_IF_ERROR(s.Int("m", &h->m, 2, 256));
//     return s.Int("ef_construction", &h->ef_construction, 1);
//   }
#pragma once

#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "locomem/config/environment.h"
#include "locomem/status.h"

namespace locomem::config {

/// Parses YAML text; `source` (a file name) appears in messages. An empty
/// document is an empty map. INVALID_ARGUMENT with the position when malformed.
Result<YAML::Node> ParseYaml(const std::string& text, std::string_view source);
/// Reads and parses a file: NOT_FOUND when it cannot be read.
Result<YAML::Node> LoadYamlFile(const std::string& path);

/// `config: unknown key 'PATH' (known: a, b)`.
Status UnknownKey(std::string_view path, const std::vector<std::string>& known, std::string_view where = "");
/// `config: 'PATH' must be EXPECTED, got 'GOT'`.
Status InvalidValue(std::string_view path, std::string_view expected, std::string_view got,
                    std::string_view where = "");

/// The effective values bound while parsing, by dotted path, in parse order.
/// Each binding renders the field's current value, so the dump shows what the
/// program runs with after every override. Secrets render as "<redacted>".
class Recorder {
 public:
  using Render = std::function<YAML::Node()>;
  /// Binds `path`; a path bound again keeps its first place and the new render.
  void Bind(const std::string& path, Render render);
  /// The bound values as one YAML document (nested mappings by path).
  std::string Dump() const;

 private:
  std::vector<std::pair<std::string, Render>> bindings_;
  std::map<std::string, std::size_t> index_;
};

/// One mapping of a configuration document and its dotted path ("" = root).
/// Cheap to copy; children share the source name and recorder.
class Section {
 public:
  /// The root section of a document read from `source` (a file name or "").
  /// `path` prefixes every key ("agent" when the document is the agent section).
  static Section Root(YAML::Node node, std::string source = "", Recorder* recorder = nullptr,
                      std::string path = "");

  const std::string& path() const { return path_; }
  /// The dotted path of `key` in this section ("ltm.hnsw" + "m" = "ltm.hnsw.m").
  std::string KeyPath(std::string_view key) const;
  /// True when the section was given (a non-null node).
  bool present() const;
  /// True when `key` is given and not null.
  bool Has(std::string_view key) const;
  /// The sub-section `key` (absent = an empty section whose getters keep defaults).
  Section Child(std::string_view key) const;
  /// The raw node (absent = a null node): for lists of sections.
  YAML::Node node() const { return node_; }
  /// The items of the sequence `key`, each a section "key[i]"; INVALID_ARGUMENT
  /// when `key` is given but not a sequence.
  Result<std::vector<Section>> Items(std::string_view key) const;

  /// INVALID_ARGUMENT for the first key outside `known`, or when the section
  /// is given but is not a mapping.
  Status CheckKeys(std::initializer_list<std::string_view> known) const;
  Status CheckKeys(const std::vector<std::string>& known) const;

  Status String(std::string_view key, std::string* out) const;
  /// A string printed as "<redacted>" by the recorder (API keys, tokens).
  /// "<redacted>" read back (a printed configuration) is not a value: `*out` stays.
  Status Secret(std::string_view key, std::string* out) const;
  Status Bool(std::string_view key, bool* out) const;
  Status Int(std::string_view key, int* out, std::int64_t min = std::numeric_limits<int>::min(),
             std::int64_t max = std::numeric_limits<int>::max()) const;
  Status Int(std::string_view key, std::int64_t* out,
             std::int64_t min = std::numeric_limits<std::int64_t>::min(),
             std::int64_t max = std::numeric_limits<std::int64_t>::max()) const;
  Status Int(std::string_view key, std::size_t* out, std::int64_t min = 0,
             std::int64_t max = std::numeric_limits<std::int64_t>::max()) const;
  Status Double(std::string_view key, double* out, double min = -std::numeric_limits<double>::infinity(),
                double max = std::numeric_limits<double>::infinity()) const;
  Status Double(std::string_view key, float* out, double min = -std::numeric_limits<double>::infinity(),
                double max = std::numeric_limits<double>::infinity()) const;
  /// Whole milliseconds (`timeout_ms: 2000`), at least `min_ms`.
  Status Millis(std::string_view key, std::chrono::milliseconds* out, std::int64_t min_ms = 0) const;
  /// Seconds, fractions allowed (`idle_eviction_seconds: 1800`), >= 0.
  Status Seconds(std::string_view key, std::chrono::milliseconds* out) const;
  Status Seconds(std::string_view key, std::chrono::steady_clock::duration* out) const;
  Status StringList(std::string_view key, std::vector<std::string>* out) const;
  Status StringMap(std::string_view key, std::map<std::string, std::string>* out) const;

  /// One of the named values (`sync: full|normal`).
  template <typename E>
  Status Enum(std::string_view key, E* out, std::vector<std::pair<std::string, E>> names) const {
    std::vector<std::string> labels;
    for (const auto& [label, value] : names) labels.push_back(label);
    Bind(key, [out, names] {
      for (const auto& [label, value] : names)
        if (value == *out) return YAML::Node(label);
      return YAML::Node();
    });
    std::string text;
    LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, OneOf(labels), &text));
    if (!given) return Status::Ok();
    for (const auto& [label, value] : names) {
      if (label == text) {
        *out = value;
        return Status::Ok();
      }
    }
    return Invalid(key, OneOf(labels), text);
  }

  /// A secret that is never read from the file (it comes from `source`, an
  /// environment variable or a file key): `key` may hold only what
  /// --print-config shows for it ("" or "<redacted>"), so that the printed
  /// configuration reads back; a real value is INVALID_ARGUMENT naming
  /// `source`. Prints `*value` redacted. The caller lists `key` in CheckKeys.
  Status SecretShown(std::string_view key, const std::string* value, std::string_view source) const;

  /// Binds `key` to a custom render (values parsed by hand).
  void Bind(std::string_view key, Recorder::Render render) const;
  /// INVALID_ARGUMENT in the one format for `key` (checks done by the caller).
  Status Invalid(std::string_view key, std::string_view expected, std::string_view got) const;

 private:
  struct Context {
    std::string source;
    Recorder* recorder = nullptr;
  };
  Section(YAML::Node node, std::string path, std::shared_ptr<const Context> context);

  /// The scalar text of `key`: false when absent/null, INVALID_ARGUMENT when
  /// not a scalar (`expected` names what it should be).
  Result<bool> Scalar(std::string_view key, std::string_view expected, std::string* text) const;
  Status IntCore(std::string_view key, std::int64_t* out, std::int64_t min, std::int64_t max) const;
  YAML::Node Get(std::string_view key) const;
  std::string Where(const YAML::Node& n) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const Context> context_;
};

}  // namespace locomem::config
