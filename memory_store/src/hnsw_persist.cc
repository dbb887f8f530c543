#include "hnsw_persist.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>
#include <vector>

namespace locomem::memory {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMagic = "locomem-hnsw-graph";
constexpr int kFormatVersion = 1;

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string Hex(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string HexBytes(const std::string& s) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) {
    out.push_back(kDigits[c >> 4]);
    out.push_back(kDigits[c & 15]);
  }
  return out;
}

std::string Base(const std::string& dir, const std::string& ns, const std::string& collection) {
  return (fs::path(dir) / (Hex(Fnv1a(ns)) + "-" + collection)).string();
}

/// 64-bit checksum of a file, 8 bytes at a time (multiply-rotate mixing, not
/// cryptographic: it detects torn or damaged files, not tampering).
Result<std::pair<std::uint64_t, std::uint64_t>> FileChecksum(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open '" + path + "'");
  std::uint64_t h = 0x9E3779B97F4A7C15ULL;
  std::uint64_t size = 0;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    std::size_t i = 0;
    for (; i + 8 <= got; i += 8) {
      std::uint64_t w;
      std::memcpy(&w, buf.data() + i, 8);
      h ^= w * 0xBF58476D1CE4E5B9ULL;
      h = ((h << 27) | (h >> 37)) * 0x94D049BB133111EBULL;
    }
    for (; i < got; ++i) {
      h ^= static_cast<unsigned char>(buf[i]);
      h *= 0x100000001b3ULL;
    }
    size += got;
  }
  if (in.bad()) return DataLoss("read error on '" + path + "'");
  h ^= size;
  return std::make_pair(h, size);
}

}  // namespace

std::string GraphDirectory(const std::string& db_path) {
  return db_path + ".hnsw";
}

Status WriteGraphFiles(const HnswIndex& index, const std::string& dir, const std::string& ns,
                       const std::string& collection) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return FailedPrecondition("cannot create HNSW graph directory '" + dir + "': " + ec.message());
  const std::string base = Base(dir, ns, collection);
  const std::string graph_tmp = base + ".graph.tmp";
  const std::string meta_tmp = base + ".meta.tmp";
  LOCOMEM_RETURN_IF_ERROR(index.SaveGraph(graph_tmp));
  LOCOMEM_ASSIGN_OR_RETURN(auto sum, FileChecksum(graph_tmp));
  {
    std::ofstream meta(meta_tmp, std::ios::trunc);
    meta << kMagic << " " << kFormatVersion << "\n"
         << "namespace " << HexBytes(ns) << "\n"
         << "collection " << collection << "\n"
         << "dimension " << index.dimension() << "\n"
         << "m " << index.graph_m() << "\n"
         << "ef_construction " << index.graph_ef_construction() << "\n"
         << "graph_bytes " << sum.second << "\n"
         << "graph_checksum " << Hex(sum.first) << "\n";
    meta.flush();
    if (!meta) return Internal("cannot write '" + meta_tmp + "'");
  }
  fs::rename(graph_tmp, base + ".graph", ec);
  if (!ec) fs::rename(meta_tmp, base + ".meta", ec);
  if (ec) return Internal("cannot rename HNSW graph files in '" + dir + "': " + ec.message());
  return Status::Ok();
}

Result<std::unique_ptr<HnswIndex>> ReadGraphFiles(const std::string& dir, const std::string& ns,
                                                  const std::string& collection, int dimension,
                                                  const HnswParams& params) {
  const std::string base = Base(dir, ns, collection);
  const std::string meta_path = base + ".meta";
  const std::string graph_path = base + ".graph";
  std::ifstream meta(meta_path);
  if (!meta) return NotFound("no graph file '" + meta_path + "'");
  std::map<std::string, std::string> fields;
  std::string line;
  std::string header;
  std::getline(meta, header);
  if (header != std::string(kMagic) + " " + std::to_string(kFormatVersion))
    return DataLoss("'" + meta_path + "' is not a version " + std::to_string(kFormatVersion) +
                    " graph meta file");
  while (std::getline(meta, line)) {
    std::istringstream in(line);
    std::string key, value;
    in >> key >> value;
    if (!key.empty()) fields[key] = value;
  }
  for (const char* key :
       {"namespace", "collection", "dimension", "m", "ef_construction", "graph_bytes", "graph_checksum"}) {
    if (fields.count(key) == 0) return DataLoss("'" + meta_path + "' lacks '" + key + "'");
  }
  if (fields["namespace"] != HexBytes(ns) || fields["collection"] != collection)
    return FailedPrecondition("'" + meta_path + "' belongs to another namespace or collection");
  if (fields["dimension"] != std::to_string(dimension))
    return FailedPrecondition("'" + meta_path + "' holds " + fields["dimension"] +
                              "-d vectors, the namespace " + std::to_string(dimension) + "-d");
  if (fields["m"] != std::to_string(std::max<std::size_t>(2, params.m)) ||
      fields["ef_construction"] !=
          std::to_string(std::max(std::max<std::size_t>(2, params.m), params.ef_construction))) {
    return FailedPrecondition("'" + meta_path + "' was built with m=" + fields["m"] +
                              " ef_construction=" + fields["ef_construction"] +
                              ", the configuration asks for m=" + std::to_string(params.m) +
                              " ef_construction=" + std::to_string(params.ef_construction));
  }
  auto sum = FileChecksum(graph_path);
  if (!sum.ok()) return DataLoss("graph file '" + graph_path + "' is missing or unreadable");
  if (std::to_string(sum->second) != fields["graph_bytes"] || Hex(sum->first) != fields["graph_checksum"])
    return DataLoss("graph file '" + graph_path + "' does not match its checksum (torn or damaged)");
  return HnswIndex::LoadGraph(graph_path, dimension, params);
}

}  // namespace locomem::memory
