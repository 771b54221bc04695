// LoadAsset: picks the loader from the bytes (GLB magic, JSON object, BVH HIERARCHY).
#include <cstdio>
#include <cstring>
#include <string>

#include "egomap/io.h"

namespace egomap {

Expected<Asset> LoadAsset(Span<const uint8_t> bytes, const LoadOptions& options) {
  const std::string file = options.name.empty() ? std::string("input") : options.name;
  if (bytes.empty()) return Status::Error(file + ": empty input");
  if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0)
    return LoadGltf(bytes, options);
  // Skip a UTF-8 byte order mark and leading white space before looking at the text.
  size_t i = 0;
  if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3;
  while (i < bytes.size() &&
         (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n'))
    ++i;
  if (i < bytes.size() && bytes[i] == '{') return LoadGltf(bytes, options);
  static const char kHierarchy[] = "HIERARCHY";
  const size_t n = sizeof(kHierarchy) - 1;
  if (bytes.size() - i >= n && std::memcmp(bytes.data() + i, kHierarchy, n) == 0)
    return LoadBvh(bytes, options);
  const std::string& hint = options.formatHint;
  if (hint == "bvh") return LoadBvh(bytes, options);
  if (hint == "gltf" || hint == "glb" || hint == "vrm" || hint == "vrma")
    return LoadGltf(bytes, options);
  std::string start;
  for (size_t k = i; k < bytes.size() && start.size() < 8; ++k)
    start += (bytes[k] >= 32 && bytes[k] < 127) ? static_cast<char>(bytes[k]) : '?';
  return Status::Error(file +
                       ": unrecognised format (expected GLB, glTF JSON, VRM, VRMA or BVH; "
                       "the data starts with '" +
                       start + "')");
}

Expected<std::vector<uint8_t>> ReadFileBytes(const std::string& path, uint64_t maxBytes) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return Status::Error(path + ": cannot open the file");
  std::vector<uint8_t> bytes;
  uint8_t chunk[65536];
  size_t got = 0;
  while ((got = std::fread(chunk, 1, sizeof(chunk), f)) > 0) {
    if (bytes.size() + got > maxBytes) {
      std::fclose(f);
      return Status::Error(path + ": the file is larger than the limit of " +
                           std::to_string(maxBytes) + " bytes");
    }
    bytes.insert(bytes.end(), chunk, chunk + got);
  }
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return Status::Error(path + ": read error");
  return bytes;
}

}  // namespace egomap
