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
#include "io/gltf_internal.h"

namespace egomap {
namespace {

using gltf::Array;
using gltf::BinBuilder;
using gltf::json;
using gltf::kArrayBuffer;
using gltf::kElementArrayBuffer;
using gltf::kFloat;
using gltf::kUnsignedInt;
using gltf::kUnsignedShort;

std::string S(size_t v) { return std::to_string(v); }

bool Finite(const float* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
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

void AddChild(json* nodes, int parent, int child) {
  json& node = (*nodes)[parent];
  if (!node.contains("children")) node["children"] = json::array();
  node["children"].push_back(child);
}

// One node per joint with its rest transform; roots go into the scene.
Status WriteJointNodes(const Skeleton& skeleton, json* nodes, json* sceneNodes) {
  const int n = skeleton.jointCount();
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
    nodes->push_back({{"name", skeleton.names[j]},
                      {"translation", Array(&t.translation.x, 3)},
                      {"rotation", Array(r, 4)},
                      {"scale", Array(&t.scale.x, 3)}});
  }
  for (int j = 0; j < n; ++j) {
    if (skeleton.parents[j] >= 0) {
      AddChild(nodes, skeleton.parents[j], j);
    } else {
      sceneNodes->push_back(j);
    }
  }
  return Status::Ok();
}

// The skins, their inverse bind matrices made exactly affine (the validator checks the last row).
Status WriteSkins(const Asset& asset, BinBuilder* bin, json* skins) {
  const int n = asset.skeleton.jointCount();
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
      ibm[k][0][3] = ibm[k][1][3] = ibm[k][2][3] = 0.0f;
      ibm[k][3][3] = 1.0f;
      joints.push_back(skin.joints[k]);
    }
    int accessor = bin->AddAccessor(&ibm[0][0][0], ibm.size(), kFloat, "MAT4", 16, 0);
    skins->push_back({{"name", skin.name}, {"joints", joints}, {"inverseBindMatrices", accessor}});
  }
  return Status::Ok();
}

// One glTF mesh per (node, skin), since a node carries one mesh and one skin; a second mesh of
// a node hangs on an extra child node.
Status WriteMeshes(const Asset& asset, BinBuilder* bin, json* nodes, json* sceneNodes,
                   json* meshes, json* materials) {
  const int n = asset.skeleton.jointCount();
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
    EGOMAP_RETURN_IF_ERROR(WriteMeshGroup(asset, group.second, bin, materials, &mesh));
    if (mesh.is_null()) continue;
    const int node = group.first.first, skin = group.first.second;
    int target = node;
    if (node < 0 || nodeHasMesh[node]) {
      target = static_cast<int>(nodes->size());
      nodes->push_back({{"name", mesh["name"].get<std::string>() + "_mesh"}});
      if (node >= 0) {
        AddChild(nodes, node, target);
      } else {
        sceneNodes->push_back(target);
      }
    } else {
      nodeHasMesh[node] = 1;
    }
    (*nodes)[target]["mesh"] = meshes->size();
    if (skin >= 0) (*nodes)[target]["skin"] = skin;
    meshes->push_back(std::move(mesh));
  }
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
  json nodes = json::array(), sceneNodes = json::array();
  EGOMAP_RETURN_IF_ERROR(WriteJointNodes(skeleton, &nodes, &sceneNodes));
  json skins = json::array();
  EGOMAP_RETURN_IF_ERROR(WriteSkins(asset, &bin, &skins));
  json meshes = json::array(), materials = json::array();
  if (options.includeMeshes)
    EGOMAP_RETURN_IF_ERROR(WriteMeshes(asset, &bin, &nodes, &sceneNodes, &meshes, &materials));

  json animations = json::array();
  std::map<std::vector<float>, int> inputs;
  std::vector<int> nodeOfJoint(static_cast<size_t>(n));
  for (int j = 0; j < n; ++j) nodeOfJoint[j] = j;
  for (size_t c = 0; c < clips.size(); ++c) {
    Status st = gltf::WriteClip(clips[c], c, nodeOfJoint, &bin, &inputs, &animations);
    if (!st.ok()) return Status::Error("WriteGlb: " + st.message());
  }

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
  auto glb = gltf::AssembleGlb(std::move(text), std::move(bin.bin()));
  if (!glb.ok()) return Status::Error("WriteGlb: " + glb.message());
  return glb;
}

}  // namespace egomap
