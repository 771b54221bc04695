// Shared glTF pieces (gltf_internal.h): base64, GLB chunks, the bufferView/accessor builder and
// the animation writer used by both WriteGlb and ExportGltf.
#include "io/gltf_internal.h"

#include <cmath>
#include <cstring>

namespace egomap::gltf {
namespace {

std::string S(uint64_t v) { return std::to_string(v); }

bool Finite(const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

void AppendU32(std::vector<uint8_t>* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<uint8_t>((v >> (8 * i)) & 0xFF));
}

const char* PathName(TrackPath p) {
  switch (p) {
    case TrackPath::kTranslation:
      return "translation";
    case TrackPath::kRotation:
      return "rotation";
    case TrackPath::kScale:
      return "scale";
  }
  return "rotation";
}

const char* InterpolationName(Interpolation i) {
  switch (i) {
    case Interpolation::kLinear:
      return "LINEAR";
    case Interpolation::kStep:
      return "STEP";
    case Interpolation::kCubicSpline:
      return "CUBICSPLINE";
  }
  return "LINEAR";
}

}  // namespace

uint32_t ReadU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

bool DecodeBase64(const char* text, size_t size, std::vector<uint8_t>* out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+' || c == '-') return 62;
    if (c == '/' || c == '_') return 63;
    return -1;
  };
  out->clear();
  out->reserve(size / 4 * 3);
  uint32_t acc = 0;
  int bits = 0;
  for (size_t i = 0; i < size; ++i) {
    char c = text[i];
    if (c == '=') break;
    if (c == '\n' || c == '\r' || c == ' ') continue;
    int v = value(c);
    if (v < 0) return false;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out->push_back(static_cast<uint8_t>((acc >> bits) & 0xFF));
    }
  }
  return true;
}

std::string PercentDecode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
      };
      int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
      if (hi >= 0 && lo >= 0) {
        out.push_back(static_cast<char>(hi * 16 + lo));
        i += 2;
        continue;
      }
    }
    out.push_back(s[i]);
  }
  return out;
}

Status SplitGlb(Span<const uint8_t> bytes, GlbChunks* out) {
  std::string* jsonText = &out->jsonText;
  if (bytes.size() < 12)
    return Status::Error("truncated GLB: " + S(bytes.size()) + " bytes, the header alone needs 12");
  if (ReadU32(bytes.data()) != kGlbMagic) return Status::Error("not a GLB: wrong magic");
  const uint32_t version = ReadU32(bytes.data() + 4);
  if (version != 2)
    return Status::Error("GLB version " + S(version) + " is not supported (only glTF 2.0)");
  const uint64_t length = ReadU32(bytes.data() + 8);
  if (length > bytes.size())
    return Status::Error("truncated GLB: the header says " + S(length) + " bytes, only " +
                   S(bytes.size()) + " are present");
  if (length < 20) return Status::Error("truncated GLB: no JSON chunk");
  uint64_t offset = 12;
  int chunk = 0;
  bool haveJson = false;
  while (offset + 8 <= length) {
    const uint64_t chunkLength = ReadU32(bytes.data() + offset);
    const uint32_t chunkType = ReadU32(bytes.data() + offset + 4);
    const uint64_t start = offset + 8;
    if (chunkLength > length - start)
      return Status::Error("truncated GLB: chunk " + std::to_string(chunk) + " declares " +
                     S(chunkLength) + " bytes, only " + S(length - start) + " remain");
    if (chunk == 0) {
      if (chunkType != kChunkJson) return Status::Error("GLB: the first chunk is not JSON");
      jsonText->assign(reinterpret_cast<const char*>(bytes.data() + start),
                       static_cast<size_t>(chunkLength));
      haveJson = true;
    } else if (chunkType == kChunkBin && !out->haveBin) {
      out->bin = Span<const uint8_t>(bytes.data() + start, static_cast<size_t>(chunkLength));
      out->haveBin = true;
    }
    offset = start + (chunkLength + 3) / 4 * 4;  // chunks are 4-byte aligned
    ++chunk;
  }
  if (!haveJson) return Status::Error("truncated GLB: no JSON chunk");
  return Status::Ok();
}

Status WriteClip(const AnimationClip& clip, size_t clipIndex, const std::vector<int>& nodeOfJoint,
                 BinBuilder* bin, std::map<std::vector<float>, int>* inputs, json* animations) {
  const int jointCount = static_cast<int>(nodeOfJoint.size());
  json channels = json::array(), samplers = json::array();
  std::vector<char> targeted(static_cast<size_t>(jointCount) * 3, 0);
  for (size_t t = 0; t < clip.tracks.size(); ++t) {
    const Track& track = clip.tracks[t];
    const std::string where =
        "clip " + S(clipIndex) + " '" + clip.name + "' track " + S(t);
    if (track.joint < 0 || track.joint >= jointCount)
      return Status::Error(where + ": joint " + std::to_string(track.joint) + " out of range");
    char& seen = targeted[static_cast<size_t>(track.joint) * 3 + static_cast<int>(track.path)];
    if (seen) return Status::Error(where + ": a second track for the same joint and path");
    seen = 1;
    const size_t keys = track.times.size();
    Interpolation interpolation = track.interpolation;
    const size_t perKey = interpolation == Interpolation::kCubicSpline ? 3 : 1;
    if (keys == 0 || track.values.size() != keys * perKey)
      return Status::Error(where + ": " + S(keys) + " keys and " + S(track.values.size()) +
                           " values");
    for (size_t k = 0; k < keys; ++k) {
      if (!std::isfinite(track.times[k]) || track.times[k] < 0.0f)
        return Status::Error(where + ": key " + S(k) + " has an invalid time");
      if (k > 0 && !(track.times[k] > track.times[k - 1]))
        return Status::Error(where + ": key times are not strictly increasing at key " + S(k));
    }
    const bool rotation = track.path == TrackPath::kRotation;
    const int comps = rotation ? 4 : 3;
    std::vector<float> out;
    out.reserve(track.values.size() * comps);
    for (size_t v = 0; v < track.values.size(); ++v) {
      glm::vec4 value = track.values[v];
      if (!Finite(&value.x, 4)) return Status::Error(where + ": non-finite value " + S(v));
      if (rotation && (perKey == 1 || v % 3 == 1)) {
        float len = glm::length(value);
        if (len < 1e-12f) return Status::Error(where + ": zero quaternion at value " + S(v));
        value /= len;
      }
      for (int c = 0; c < comps; ++c) out.push_back(value[c]);
    }
    int input;
    auto found = inputs->find(track.times);
    if (found != inputs->end()) {
      input = found->second;
    } else {
      const float lo = track.times.front(), hi = track.times.back();
      input = bin->AddAccessor(track.times.data(), keys, kFloat, "SCALAR", 1, 0,
                               json::array({static_cast<double>(lo)}),
                               json::array({static_cast<double>(hi)}));
      (*inputs)[track.times] = input;
    }
    int output = bin->AddAccessor(out.data(), track.values.size(), kFloat,
                                  rotation ? "VEC4" : "VEC3", comps, 0);
    samplers.push_back({{"input", input},
                        {"output", output},
                        {"interpolation", InterpolationName(interpolation)}});
    channels.push_back({{"sampler", samplers.size() - 1},
                        {"target", {{"node", nodeOfJoint[track.joint]}, {"path", PathName(track.path)}}}});
  }
  if (channels.empty()) return Status::Ok();  // glTF animations need at least one channel
  animations->push_back({{"name", clip.name}, {"channels", channels}, {"samplers", samplers}});
  return Status::Ok();
}


int BinBuilder::AddView(const void* data, size_t bytes, int target) {
  while (bin_.size() % 4 != 0) bin_.push_back(0);
  json view = {{"buffer", buffer_}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
  if (target != 0) view["target"] = target;
  const uint8_t* p = static_cast<const uint8_t*>(data);
  bin_.insert(bin_.end(), p, p + bytes);
  views_.push_back(std::move(view));
  return static_cast<int>(views_.size() - 1);
}

int BinBuilder::AddAccessor(const void* data, size_t count, int componentType, const char* type,
                            int components, int target, json min, json max) {
  const size_t componentSize = componentType == kUnsignedShort ? 2 : 4;
  int view = AddView(data, count * components * componentSize, target);
  json a = {{"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
  if (!min.is_null()) a["min"] = std::move(min);
  if (!max.is_null()) a["max"] = std::move(max);
  accessors_.push_back(std::move(a));
  return static_cast<int>(accessors_.size() - 1);
}

json Array(const float* v, size_t n) {
  json a = json::array();
  for (size_t i = 0; i < n; ++i) a.push_back(static_cast<double>(v[i]));
  return a;
}

const std::vector<uint8_t>* FindResource(
    const std::vector<std::pair<std::string, std::vector<uint8_t>>>& resources,
    const std::string& uri) {
  for (const auto& resource : resources)
    if (resource.first == uri) return &resource.second;
  const std::string decoded = PercentDecode(uri);
  for (const auto& resource : resources)
    if (resource.first == decoded) return &resource.second;
  return nullptr;
}

Expected<std::vector<uint8_t>> AssembleGlb(std::string text, std::vector<uint8_t> bin) {
  while (text.size() % 4 != 0) text.push_back(' ');
  while (bin.size() % 4 != 0) bin.push_back(0);
  const uint64_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin.size());
  if (total > 0xFFFFFFFFull) return Status::Error("the GLB would exceed 4 GiB");
  std::vector<uint8_t> out;
  out.reserve(static_cast<size_t>(total));
  AppendU32(&out, kGlbMagic);
  AppendU32(&out, 2);
  AppendU32(&out, static_cast<uint32_t>(total));
  AppendU32(&out, static_cast<uint32_t>(text.size()));
  AppendU32(&out, kChunkJson);
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    AppendU32(&out, static_cast<uint32_t>(bin.size()));
    AppendU32(&out, kChunkBin);
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

}  // namespace egomap::gltf
