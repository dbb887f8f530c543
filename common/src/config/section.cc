#include "locomem/config/section.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "locomem/config/environment.h"

namespace locomem::config {
namespace {

std::string Position(const YAML::Mark& m, std::string_view source) {
  if (m.line < 0) return source.empty() ? "" : " in " + std::string(source);
  const std::string lc = std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  return source.empty() ? " at line " + lc : " at " + std::string(source) + ":" + lc;
}

std::string Describe(const YAML::Node& n) {
  if (n.IsSequence()) return "<list>";
  if (n.IsMap()) return "<mapping>";
  return n.IsScalar() ? n.Scalar() : "";
}

// The limits of an int field's own type are not worth stating: "an integer".
std::string IntRange(std::int64_t min, std::int64_t max) {
  const bool lo = min > std::numeric_limits<int>::min(), hi = max < std::numeric_limits<int>::max();
  if (!lo && !hi) return "an integer";
  if (!hi) return "an integer >= " + std::to_string(min);
  if (!lo) return "an integer <= " + std::to_string(max);
  return "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
}

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// The shortest text that reads back as `v` (0.1, not 0.10000000000000001).
YAML::Node DoubleNode(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? YAML::Node(std::string(buf, end)) : YAML::Node(v);
}

std::string DoubleRange(double min, double max) {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi) return "a number";
  if (!hi) return "a number >= " + Number(min);
  if (!lo) return "a number <= " + Number(max);
  return "a number in [" + Number(min) + ", " + Number(max) + "]";
}

}  // namespace

Result<YAML::Node> ParseYaml(const std::string& text, std::string_view source) {
  try {
    YAML::Node root = YAML::Load(text);
    if (root.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return root;
  } catch (const YAML::Exception& e) {
    return InvalidArgument("config: invalid YAML: " + e.msg + Position(e.mark, source));
  }
}

Result<YAML::Node> LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("config: cannot read config file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseYaml(ss.str(), path);
}

Status UnknownKey(std::string_view path, const std::vector<std::string>& known, std::string_view where) {
  std::string list;
  for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
  return InvalidArgument("config: unknown key '" + std::string(path) + "' (known: " + list + ")" +
                         std::string(where));
}

Status InvalidValue(std::string_view path, std::string_view expected, std::string_view got,
                    std::string_view where) {
  return InvalidArgument("config: '" + std::string(path) + "' must be " + std::string(expected) + ", got '" +
                         std::string(got) + "'" + std::string(where));
}

void Recorder::Bind(const std::string& path, Render render) {
  if (auto it = index_.find(path); it != index_.end()) {
    bindings_[it->second].second = std::move(render);
    return;
  }
  index_.emplace(path, bindings_.size());
  bindings_.emplace_back(path, std::move(render));
}

namespace {

// The dotted paths as a tree, children in binding order. Names and subtrees
// are two parallel vectors: a vector may hold the incomplete Tree, a pair may
// not (clang with libstdc++ refuses std::pair<std::string, Tree> here).
struct Tree {
  std::vector<std::string> names;
  std::vector<Tree> children;
  const Recorder::Render* render = nullptr;

  Tree& At(const std::string& name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return children[i];
    names.push_back(name);
    return children.emplace_back();
  }

  void Emit(YAML::Emitter& out) const {
    if (render != nullptr && children.empty()) {
      out << (*render)();
      return;
    }
    out << YAML::BeginMap;
    for (std::size_t i = 0; i < names.size(); ++i) {
      out << YAML::Key << names[i] << YAML::Value;
      children[i].Emit(out);
    }
    out << YAML::EndMap;
  }
};

}  // namespace

std::string Recorder::Dump() const {
  Tree root;
  for (const auto& [path, render] : bindings_) {
    Tree* t = &root;
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = path.find('.', start);
      t = &t->At(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    t->render = &render;
  }
  YAML::Emitter out;
  root.Emit(out);
  return std::string(out.c_str()) + "\n";
}

Section::Section(YAML::Node node, std::string path, std::shared_ptr<const Context> context)
    : node_(std::move(node)), path_(std::move(path)), context_(std::move(context)) {}

Section Section::Root(YAML::Node node, std::string source, Recorder* recorder, std::string path) {
  auto context = std::make_shared<Context>();
  context->source = std::move(source);
  context->recorder = recorder;
  return Section(std::move(node), std::move(path), std::move(context));
}

std::string Section::KeyPath(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool Section::present() const {
  return node_.IsDefined() && !node_.IsNull();
}

YAML::Node Section::Get(std::string_view key) const {
  // A missing key of a const yaml-cpp node is an "invalid" node whose type
  // queries throw: only look up keys of a mapping, and hand out null nodes.
  if (!node_.IsDefined() || !node_.IsMap()) return YAML::Node();
  const YAML::Node& self = node_;
  const YAML::Node v = self[std::string(key)];
  return v.IsDefined() ? v : YAML::Node();
}

bool Section::Has(std::string_view key) const {
  const YAML::Node v = Get(key);
  return v.IsDefined() && !v.IsNull();
}

Section Section::Child(std::string_view key) const {
  return Section(Get(key), KeyPath(key), context_);
}

Result<std::vector<Section>> Section::Items(std::string_view key) const {
  std::vector<Section> out;
  const YAML::Node v = Get(key);
  if (!v.IsDefined() || v.IsNull()) return out;
  if (!v.IsSequence()) return Invalid(key, "a list", Describe(v));
  for (std::size_t i = 0; i < v.size(); ++i) {
    out.push_back(Section(v[i], KeyPath(key) + "[" + std::to_string(i) + "]", context_));
  }
  return out;
}

std::string Section::Where(const YAML::Node& n) const {
  return Position(n.IsDefined() ? n.Mark() : YAML::Mark::null_mark(), context_->source);
}

Status Section::CheckKeys(std::initializer_list<std::string_view> known) const {
  return CheckKeys(std::vector<std::string>(known.begin(), known.end()));
}

Status Section::CheckKeys(const std::vector<std::string>& known) const {
  if (!present()) return Status::Ok();
  if (!node_.IsMap()) {
    return InvalidValue(path_.empty() ? "(document)" : path_, "a mapping", Describe(node_), Where(node_));
  }
  for (const auto& kv : node_) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : Describe(kv.first);
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      return UnknownKey(KeyPath(key), known, Where(kv.first));
    }
  }
  return Status::Ok();
}

Status Section::SecretShown(std::string_view key, const std::string* value, std::string_view source) const {
  std::string shown;
  LOCOMEM_RETURN_IF_ERROR(String(key, &shown));
  // The message never repeats the value: it is a secret.
  if (!shown.empty() && shown != "<redacted>")
    return InvalidArgument("config: '" + KeyPath(key) +
                           "' is a secret, not read from the configuration file: set " + std::string(source) +
                           " instead" + Where(Get(key)));
  Bind(key, [value] { return YAML::Node(value->empty() ? "" : "<redacted>"); });
  return Status::Ok();
}

void Section::Bind(std::string_view key, Recorder::Render render) const {
  if (context_->recorder != nullptr) context_->recorder->Bind(KeyPath(key), std::move(render));
}

Status Section::Invalid(std::string_view key, std::string_view expected, std::string_view got) const {
  return InvalidValue(KeyPath(key), expected, got, Where(Get(key)));
}

Result<bool> Section::Scalar(std::string_view key, std::string_view expected, std::string* text) const {
  const YAML::Node v = Get(key);
  if (!v.IsDefined() || v.IsNull()) return false;
  if (!v.IsScalar()) return Invalid(key, expected, Describe(v));
  *text = v.Scalar();
  return true;
}

Status Section::String(std::string_view key, std::string* out) const {
  Bind(key, [out] { return YAML::Node(*out); });
  std::string text;
  LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, "a string", &text));
  if (given) *out = std::move(text);
  return Status::Ok();
}

Status Section::Secret(std::string_view key, std::string* out) const {
  std::string given = *out;
  LOCOMEM_RETURN_IF_ERROR(String(key, &given));
  // What --print-config printed for a secret is not one: reading the printed
  // file back leaves the value to the environment (or the default).
  if (given != "<redacted>") *out = std::move(given);
  Bind(key, [out] { return YAML::Node(out->empty() ? "" : "<redacted>"); });
  return Status::Ok();
}

Status Section::Bool(std::string_view key, bool* out) const {
  Bind(key, [out] { return YAML::Node(*out); });
  std::string text;
  LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, "true or false", &text));
  if (!given) return Status::Ok();
  const auto v = ParseBool(text);
  if (!v) return Invalid(key, "true or false", text);
  *out = *v;
  return Status::Ok();
}

Status Section::IntCore(std::string_view key, std::int64_t* out, std::int64_t min, std::int64_t max) const {
  const std::string expected = IntRange(min, max);
  std::string text;
  LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, expected, &text));
  if (!given) return Status::Ok();
  const auto v = ParseInt(text);
  if (!v || *v < min || *v > max) return Invalid(key, expected, text);
  *out = *v;
  return Status::Ok();
}

Status Section::Int(std::string_view key, std::int64_t* out, std::int64_t min, std::int64_t max) const {
  Bind(key, [out] { return YAML::Node(*out); });
  return IntCore(key, out, min, max);
}

Status Section::Int(std::string_view key, int* out, std::int64_t min, std::int64_t max) const {
  Bind(key, [out] { return YAML::Node(*out); });
  std::int64_t v = *out;
  LOCOMEM_RETURN_IF_ERROR(IntCore(key, &v, std::max<std::int64_t>(min, std::numeric_limits<int>::min()),
                                  std::min<std::int64_t>(max, std::numeric_limits<int>::max())));
  *out = static_cast<int>(v);
  return Status::Ok();
}

Status Section::Int(std::string_view key, std::size_t* out, std::int64_t min, std::int64_t max) const {
  Bind(key, [out] { return YAML::Node(*out); });
  auto v = static_cast<std::int64_t>(*out);
  LOCOMEM_RETURN_IF_ERROR(IntCore(key, &v, std::max<std::int64_t>(min, 0), max));
  *out = static_cast<std::size_t>(v);
  return Status::Ok();
}

Status Section::Double(std::string_view key, double* out, double min, double max) const {
  Bind(key, [out] { return DoubleNode(*out); });
  const std::string expected = DoubleRange(min, max);
  std::string text;
  LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, expected, &text));
  if (!given) return Status::Ok();
  const auto v = ParseDouble(text);
  if (!v || *v < min || *v > max) return Invalid(key, expected, text);
  *out = *v;
  return Status::Ok();
}

Status Section::Double(std::string_view key, float* out, double min, double max) const {
  double v = *out;
  LOCOMEM_RETURN_IF_ERROR(Double(key, &v, min, max));
  Bind(key, [out] { return DoubleNode(*out); });
  *out = static_cast<float>(v);
  return Status::Ok();
}

Status Section::Millis(std::string_view key, std::chrono::milliseconds* out, std::int64_t min_ms) const {
  Bind(key, [out] { return YAML::Node(static_cast<std::int64_t>(out->count())); });
  std::int64_t ms = out->count();
  LOCOMEM_RETURN_IF_ERROR(IntCore(key, &ms, min_ms, std::numeric_limits<std::int64_t>::max()));
  *out = std::chrono::milliseconds(ms);
  return Status::Ok();
}

Status Section::Seconds(std::string_view key, std::chrono::milliseconds* out) const {
  Bind(key, [out] { return DoubleNode(static_cast<double>(out->count()) / 1000.0); });
  std::string text;
  LOCOMEM_ASSIGN_OR_RETURN(bool given, Scalar(key, "a number of seconds >= 0", &text));
  if (!given) return Status::Ok();
  const auto v = ParseDouble(text);
  if (!v || *v < 0) return Invalid(key, "a number of seconds >= 0", text);
  *out = std::chrono::milliseconds(static_cast<std::int64_t>(std::llround(*v * 1000.0)));
  return Status::Ok();
}

Status Section::Seconds(std::string_view key, std::chrono::steady_clock::duration* out) const {
  auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(*out);
  LOCOMEM_RETURN_IF_ERROR(Seconds(key, &ms));
  Bind(key, [out] { return DoubleNode(std::chrono::duration<double>(*out).count()); });
  *out = ms;
  return Status::Ok();
}

Status Section::StringList(std::string_view key, std::vector<std::string>* out) const {
  Bind(key, [out] {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& s : *out) n.push_back(s);
    return n;
  });
  const YAML::Node v = Get(key);
  if (!v.IsDefined() || v.IsNull()) return Status::Ok();
  if (!v.IsSequence()) return Invalid(key, "a list of strings", Describe(v));
  std::vector<std::string> items;
  for (const auto& item : v) {
    if (!item.IsScalar()) return Invalid(key, "a list of strings", Describe(item));
    items.push_back(item.Scalar());
  }
  *out = std::move(items);
  return Status::Ok();
}

Status Section::StringMap(std::string_view key, std::map<std::string, std::string>* out) const {
  Bind(key, [out] {
    YAML::Node n(YAML::NodeType::Map);
    for (const auto& [k, v] : *out) n[k] = v;
    return n;
  });
  const YAML::Node v = Get(key);
  if (!v.IsDefined() || v.IsNull()) return Status::Ok();
  if (!v.IsMap()) return Invalid(key, "a mapping of strings", Describe(v));
  std::map<std::string, std::string> items;
  for (const auto& kv : v) {
    if (!kv.first.IsScalar() || !kv.second.IsScalar())
      return Invalid(key, "a mapping of strings", Describe(kv.second));
    items[kv.first.Scalar()] = kv.second.Scalar();
  }
  *out = std::move(items);
  return Status::Ok();
}

}  // namespace locomem::config
