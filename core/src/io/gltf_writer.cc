// WriteGlb: our own GLB container (docs/io-gltf.md). Node i is skeleton joint i, so a written
// file loads back with the same joint order; bytes are deterministic (sorted JSON keys, no clock).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "egomap/io.h"

namespace egomap {
namespace {

using json = nlohmann::json;

constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;
constexpr int kFloat = 5126;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

std::string S(size_t v) { return std::to_string(v); }

class BinBuilder {
 public:
  // Appends 4-byte aligned data as a new bufferView; returns its index.
  int AddView(const void* data, size_t bytes, int target) {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
    json view = {{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", bytes}};
    if (target != 0) view["target"] = target;
    const uint8_t* p = static_cast<const uint8_t*>(data);
    bin_.insert(bin_.end(), p, p + bytes);
    views_.push_back(std::move(view));
    return static_cast<int>(views_.size() - 1);
  }
  int AddAccessor(const void* data, size_t count, int componentType, const char* type,
                  int components, int target, json min = nullptr, json max = nullptr) {
    const size_t componentSize = componentType == kUnsignedShort ? 2 : 4;
    int view = AddView(data, count * components * componentSize, target);
    json a = {
        {"bufferView", view}, {"componentType", componentType}, {"count", count}, {"type", type}};
    if (!min.is_null()) a["min"] = std::move(min);
    if (!max.is_null()) a["max"] = std::move(max);
    accessors_.push_back(std::move(a));
    return static_cast<int>(accessors_.size() - 1);
  }
  std::vector<uint8_t>& bin() { return bin_; }
  json& views() { return views_; }
  json& accessors() { return accessors_; }

 private:
  std::vector<uint8_t> bin_;
  json views_ = json::array();
  json accessors_ = json::array();
};

bool Finite(const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

json Array(const float* v, size_t n) {
  json a = json::array();
  for (size_t i = 0; i < n; ++i) a.push_back(static_cast<double>(v[i]));
  return a;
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

Status WriteMeshGroup(const Asset& asset, const std::vector<size_t>& group, BinBuilder* bin,
                      json* materials, json* meshOut) {
  json primitives = json::array();
  for (size_t index : group) {
    const MeshPrimitive& prim = asset.meshes[index];
    const std::string where = "WriteGlb: mesh primitive " + S(index) + " '" + prim.name + "'";
    const size_t n = prim.positions.size();
    if (n == 0) continue;
    if (!Finite(&prim.positions[0].x, 3 * n)) return Status::Error(where + ": non-finite position");
    glm::vec3 lo = prim.positions[0], hi = prim.positions[0];
    for (const glm::vec3& p : prim.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    json attributes;
    attributes["POSITION"] = bin->AddAccessor(prim.positions.data(), n, kFloat, "VEC3", 3,
                                              kArrayBuffer, Array(&lo.x, 3), Array(&hi.x, 3));
    if (prim.normals.size() == n) {
      std::vector<glm::vec3> normals(n);
      for (size_t v = 0; v < n; ++v) {
        float len = glm::length(prim.normals[v]);
        if (!std::isfinite(len)) return Status::Error(where + ": non-finite normal");
        normals[v] = len > 1e-12f ? prim.normals[v] / len : glm::vec3(0, 0, 1);
      }
      attributes["NORMAL"] = bin->AddAccessor(normals.data(), n, kFloat, "VEC3", 3, kArrayBuffer);
    }
    if (prim.skin >= 0) {
      const size_t skinJoints = asset.skins[prim.skin].joints.size();
      if (prim.jointIndices.size() != n || prim.weights.size() != n)
        return Status::Error(where + ": skinned but joints/weights do not match the positions");
      std::vector<glm::vec4> weights(n);
      std::vector<glm::u16vec4> joints(n);
      for (size_t v = 0; v < n; ++v) {
        glm::vec4 w = prim.weights[v];
        glm::u16vec4 j = prim.jointIndices[v];
        if (!Finite(&w.x, 4)) return Status::Error(where + ": non-finite weight");
        for (int k = 0; k < 4; ++k) {
          if (w[k] < 0.0f) return Status::Error(where + ": negative weight");
          if (w[k] == 0.0f) j[k] = 0;
          if (j[k] >= skinJoints)
            return Status::Error(where + ": vertex " + S(v) + " uses joint " + S(j[k]) + " of a " +
                                 S(skinJoints) + "-joint skin");
        }
        float sum = w.x + w.y + w.z + w.w;
        weights[v] = sum > 0.0f ? w / sum : glm::vec4(1, 0, 0, 0);
        joints[v] = j;
      }
      attributes["JOINTS_0"] =
          bin->AddAccessor(joints.data(), n, kUnsignedShort, "VEC4", 4, kArrayBuffer);
      attributes["WEIGHTS_0"] =
          bin->AddAccessor(weights.data(), n, kFloat, "VEC4", 4, kArrayBuffer);
    }
    json p = {{"attributes", attributes}, {"mode", 4}, {"material", materials->size()}};
    if (!prim.indices.empty()) {
      if (prim.indices.size() % 3 != 0)
        return Status::Error(where + ": index count is not a multiple of 3");
      for (uint32_t i : prim.indices)
        if (i >= n) return Status::Error(where + ": index " + S(i) + " out of range");
      p["indices"] = bin->AddAccessor(prim.indices.data(), prim.indices.size(), kUnsignedInt,
                                      "SCALAR", 1, kElementArrayBuffer);
    }
    float color[4];
    for (int k = 0; k < 4; ++k) {
      float c = prim.baseColor[k];
      color[k] = std::isfinite(c) ? std::min(std::max(c, 0.0f), 1.0f) : 1.0f;
    }
    materials->push_back({{"name", prim.name},
                          {"pbrMetallicRoughness",
                           {{"baseColorFactor", Array(color, 4)}, {"metallicFactor", 0.0}}}});
    primitives.push_back(std::move(p));
  }
  if (primitives.empty()) return Status::Ok();
  (*meshOut)["primitives"] = std::move(primitives);
  (*meshOut)["name"] = asset.meshes[group.front()].name;
  return Status::Ok();
}

Status WriteClip(const AnimationClip& clip, size_t clipIndex, int jointCount, BinBuilder* bin,
                 std::map<std::vector<float>, int>* inputs, json* animations) {
  json channels = json::array(), samplers = json::array();
  std::vector<char> targeted(static_cast<size_t>(jointCount) * 3, 0);
  for (size_t t = 0; t < clip.tracks.size(); ++t) {
    const Track& track = clip.tracks[t];
    const std::string where =
        "WriteGlb: clip " + S(clipIndex) + " '" + clip.name + "' track " + S(t);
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
                        {"target", {{"node", track.joint}, {"path", PathName(track.path)}}}});
  }
  if (channels.empty()) return Status::Ok();  // glTF animations need at least one channel
  animations->push_back({{"name", clip.name}, {"channels", channels}, {"samplers", samplers}});
  return Status::Ok();
}

}  // namespace

Expected<std::vector<uint8_t>> WriteGlb(const Asset& asset, const std::vector<AnimationClip>& clips,
                                        const WriteOptions& options) {
  const Skeleton& skeleton = asset.skeleton;
  const int n = skeleton.jointCount();
  if (n == 0) return Status::Error("WriteGlb: the asset has no joints");
  if (skeleton.parents.size() != static_cast<size_t>(n) ||
      skeleton.restLocal.size() != static_cast<size_t>(n))
    return Status::Error("WriteGlb: inconsistent skeleton arrays");
  BinBuilder bin;
  json nodes = json::array();
  for (int j = 0; j < n; ++j) {
    const Transform& t = skeleton.restLocal[j];
    const int p = skeleton.parents[j];
    if (p >= j || p < Skeleton::kNoParent)
      return Status::Error("WriteGlb: joint " + S(j) + " has an invalid parent");
    if (!IsFinite(t.translation) || !IsFinite(t.rotation) || !IsFinite(t.scale))
      return Status::Error("WriteGlb: joint '" + skeleton.names[j] +
                           "' has a non-finite transform");
    float r[4];
    QuatToXyzw(glm::normalize(t.rotation), r);
    nodes.push_back({{"name", skeleton.names[j]},
                     {"translation", Array(&t.translation.x, 3)},
                     {"rotation", Array(r, 4)},
                     {"scale", Array(&t.scale.x, 3)}});
  }
  auto addChild = [&](int parent, int child) {
    if (!nodes[parent].contains("children")) nodes[parent]["children"] = json::array();
    nodes[parent]["children"].push_back(child);
  };
  json sceneNodes = json::array();
  for (int j = 0; j < n; ++j) {
    if (skeleton.parents[j] >= 0) {
      addChild(skeleton.parents[j], j);
    } else {
      sceneNodes.push_back(j);
    }
  }

  json skins = json::array();
  for (size_t s = 0; s < asset.skins.size(); ++s) {
    const Skin& skin = asset.skins[s];
    if (skin.joints.empty() || skin.inverseBindMatrices.size() != skin.joints.size())
      return Status::Error("WriteGlb: skin " + S(s) + " needs one inverse bind matrix per joint");
    std::vector<glm::mat4> ibm = skin.inverseBindMatrices;
    json joints = json::array();
    for (size_t k = 0; k < skin.joints.size(); ++k) {
      if (skin.joints[k] < 0 || skin.joints[k] >= n)
        return Status::Error("WriteGlb: skin " + S(s) + " joint " + S(k) + " out of range");
      if (!IsFinite(ibm[k])) return Status::Error("WriteGlb: skin " + S(s) + " non-finite IBM");
      // Affine matrices only (the validator checks the last row exactly).
      ibm[k][0][3] = ibm[k][1][3] = ibm[k][2][3] = 0.0f;
      ibm[k][3][3] = 1.0f;
      joints.push_back(skin.joints[k]);
    }
    int accessor = bin.AddAccessor(&ibm[0][0][0], ibm.size(), kFloat, "MAT4", 16, 0);
    skins.push_back({{"name", skin.name}, {"joints", joints}, {"inverseBindMatrices", accessor}});
  }

  json meshes = json::array(), materials = json::array();
  if (options.includeMeshes) {
    // One glTF mesh per (node, skin): a node carries one mesh and one skin.
    std::vector<std::pair<std::pair<int, int>, std::vector<size_t>>> groups;
    for (size_t i = 0; i < asset.meshes.size(); ++i) {
      const MeshPrimitive& prim = asset.meshes[i];
      if (prim.node >= n || prim.skin >= static_cast<int>(asset.skins.size()))
        return Status::Error("WriteGlb: mesh primitive " + S(i) + " has an invalid node or skin");
      std::pair<int, int> key(prim.node, prim.skin);
      auto it =
          std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
      if (it == groups.end()) {
        groups.push_back({key, {i}});
      } else {
        it->second.push_back(i);
      }
    }
    std::vector<char> nodeHasMesh(static_cast<size_t>(n), 0);
    for (const auto& group : groups) {
      json mesh;
      EGOMAP_RETURN_IF_ERROR(WriteMeshGroup(asset, group.second, &bin, &materials, &mesh));
      if (mesh.is_null()) continue;
      const int node = group.first.first, skin = group.first.second;
      int target = node;
      if (node < 0 || nodeHasMesh[node]) {
        // The node already carries a mesh: hang this one on an extra child node.
        target = static_cast<int>(nodes.size());
        nodes.push_back({{"name", mesh["name"].get<std::string>() + "_mesh"}});
        if (node >= 0) {
          addChild(node, target);
        } else {
          sceneNodes.push_back(target);
        }
      } else {
        nodeHasMesh[node] = 1;
      }
      nodes[target]["mesh"] = meshes.size();
      if (skin >= 0) nodes[target]["skin"] = skin;
      meshes.push_back(std::move(mesh));
    }
  }

  json animations = json::array();
  std::map<std::vector<float>, int> inputs;
  for (size_t c = 0; c < clips.size(); ++c)
    EGOMAP_RETURN_IF_ERROR(WriteClip(clips[c], c, n, &bin, &inputs, &animations));

  while (bin.bin().size() % 4 != 0) bin.bin().push_back(0);
  json root;
  root["asset"] = {{"version", "2.0"}, {"generator", options.generator}};
  root["scene"] = 0;
  root["scenes"] = json::array({{{"nodes", sceneNodes}}});
  root["nodes"] = std::move(nodes);
  if (!skins.empty()) root["skins"] = std::move(skins);
  if (!meshes.empty()) root["meshes"] = std::move(meshes);
  if (!materials.empty()) root["materials"] = std::move(materials);
  if (!animations.empty()) root["animations"] = std::move(animations);
  if (!bin.bin().empty()) {
    root["buffers"] = json::array({{{"byteLength", bin.bin().size()}}});
    root["bufferViews"] = std::move(bin.views());
    root["accessors"] = std::move(bin.accessors());
  }
  std::string text = root.dump(-1, ' ', false, json::error_handler_t::replace);
  while (text.size() % 4 != 0) text.push_back(' ');

  const size_t total = 12 + 8 + text.size() + (bin.bin().empty() ? 0 : 8 + bin.bin().size());
  if (total > 0xFFFFFFFFull) return Status::Error("WriteGlb: the file would exceed 4 GiB");
  std::vector<uint8_t> out;
  out.reserve(total);
  AppendU32(&out, 0x46546C67);  // "glTF"
  AppendU32(&out, 2);
  AppendU32(&out, static_cast<uint32_t>(total));
  AppendU32(&out, static_cast<uint32_t>(text.size()));
  AppendU32(&out, 0x4E4F534A);  // JSON
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.bin().empty()) {
    AppendU32(&out, static_cast<uint32_t>(bin.bin().size()));
    AppendU32(&out, 0x004E4942);  // BIN
    out.insert(out.end(), bin.bin().begin(), bin.bin().end());
  }
  return out;
}

}  // namespace egomap
