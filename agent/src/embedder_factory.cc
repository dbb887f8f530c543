// The embedders by name (embedders.h): the built-in ones are registry
// entries like any other, so every name is looked up in one way.
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "locomem/agent/embedders.h"

namespace locomem::agent {
namespace {

/// "a, b" of a registry's names, for messages.
template <typename Map>
std::string Names(const Map& entries, const Map* extra) {
  std::set<std::string> all;
  for (const auto& [name, make] : entries) all.insert(name);
  if (extra)
    for (const auto& [name, make] : *extra) all.insert(name);
  std::string out;
  for (const std::string& name : all) out += (out.empty() ? "" : ", ") + name;
  return out;
}

/// The embedder `name` of `extra` first (a caller may replace a built-in),
/// then of the built-ins; INVALID_ARGUMENT listing both when neither has it.
template <typename Map>
auto MakeNamed(std::string_view what, const std::string& name, const Map& builtin, const Map* extra,
               const EmbedderConfig& cfg) -> decltype(builtin.begin()->second(cfg)) {
  if (extra)
    if (const auto it = extra->find(name); it != extra->end()) return it->second(cfg);
  if (const auto it = builtin.find(name); it != builtin.end()) return it->second(cfg);
  return InvalidArgument("unknown " + std::string(what) + " embedder '" + name +
                         "' (known: " + Names(builtin, extra) + ")");
}

Status CheckDimension(std::string_view key, int dim) {
  if (dim >= 8 && dim <= 8192) return Status::Ok();
  return InvalidArgument("embedder." + std::string(key) + " is " + std::to_string(dim) +
                         ", outside [8, 8192]");
}

}  // namespace

const EmbedderRegistry& BuiltinEmbedders() {
  static const EmbedderRegistry kBuiltin = [] {
    EmbedderRegistry r;
    r.text["hashed"] = [](const EmbedderConfig& cfg) -> Result<std::shared_ptr<TextEmbedder>> {
      return std::shared_ptr<TextEmbedder>(std::make_shared<HashedTextEmbedder>(cfg.text_dim));
    };
    r.text["openai"] = [](const EmbedderConfig& cfg) -> Result<std::shared_ptr<TextEmbedder>> {
      OpenAiEmbedderConfig o = cfg.openai;
      o.dim = cfg.text_dim;
      return std::shared_ptr<TextEmbedder>(std::make_shared<OpenAiTextEmbedder>(std::move(o)));
    };
    r.image["descriptor"] = [](const EmbedderConfig& cfg) -> Result<std::shared_ptr<ImageEmbedder>> {
      return std::shared_ptr<ImageEmbedder>(std::make_shared<ImageDescriptorEmbedder>(cfg.image_dim));
    };
    return r;
  }();
  return kBuiltin;
}

Result<std::shared_ptr<TextEmbedder>> MakeTextEmbedder(const EmbedderConfig& cfg,
                                                       const EmbedderRegistry* extra) {
  LOCOMEM_RETURN_IF_ERROR(CheckDimension("text_dim", cfg.text_dim));
  return MakeNamed("text", cfg.text, BuiltinEmbedders().text, extra ? &extra->text : nullptr, cfg);
}

Result<std::shared_ptr<ImageEmbedder>> MakeImageEmbedder(const EmbedderConfig& cfg,
                                                         const EmbedderRegistry* extra) {
  LOCOMEM_RETURN_IF_ERROR(CheckDimension("image_dim", cfg.image_dim));
  return MakeNamed("image", cfg.image, BuiltinEmbedders().image, extra ? &extra->image : nullptr, cfg);
}

}  // namespace locomem::agent
