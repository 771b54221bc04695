// The rig entry point: a Rig is checked and handed to the file path's BuildCharacter as a one-skin
// Asset, so both paths calibrate from the same vertices in the same order.
#include "egomap/rig.h"

#include <algorithm>
#include <cmath>

namespace egomap {
namespace {

constexpr size_t kMaxReportedProblems = 8;  // the rest are counted

bool Finite4(const glm::vec4& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

// The Asset that BuildCharacter(asset) reads: one skin bound to skinBoundJoints, one primitive.
Asset AssetOfValidRig(const Rig& rig) {
  Asset asset;
  Skeleton& skeleton = asset.skeleton;
  skeleton.names = rig.names;
  skeleton.parents = rig.parents;
  skeleton.restLocal = rig.restLocal;
  skeleton.sourceIndex.resize(rig.names.size());
  for (size_t i = 0; i < rig.names.size(); ++i) skeleton.sourceIndex[i] = static_cast<int>(i);
  asset.bindLocal = rig.bindLocal.empty() ? rig.restLocal : rig.bindLocal;
  asset.hasHumanoidHint = rig.hasHumanoidHint;
  asset.humanoidHint = rig.humanoidHint;
  if (!rig.skinned()) return asset;

  Skin skin;
  skin.name = "rig";
  if (rig.skinBoundJoints.empty()) {
    skin.joints.resize(rig.names.size());
    for (size_t j = 0; j < rig.names.size(); ++j) skin.joints[j] = static_cast<int>(j);
  } else {
    skin.joints = rig.skinBoundJoints;
  }
  // The positions are the bind pose: each joint's inverse bind matrix undoes its bind global
  // transform, as a file's does (the skin contact metrics pose the skin with them; the
  // calibration reads the bind pose directly).
  std::vector<glm::mat4> bindGlobal(rig.names.size());
  if (!ComputeGlobalMatrices(skeleton, asset.bindLocal, bindGlobal).ok())
    bindGlobal.assign(rig.names.size(), glm::mat4(1.0f));
  skin.inverseBindMatrices.resize(skin.joints.size());
  for (size_t k = 0; k < skin.joints.size(); ++k)
    skin.inverseBindMatrices[k] = glm::inverse(bindGlobal[static_cast<size_t>(skin.joints[k])]);
  // Joint -> slot in skin.joints; a joint outside it (or -1) gets a slot past the end, which the
  // calibration skips as it skips a file's out-of-range skin joint.
  const uint16_t kNoSlot = static_cast<uint16_t>(std::min<size_t>(skin.joints.size(), 0xFFFF));
  std::vector<uint16_t> slotOf(rig.names.size(), kNoSlot);
  for (size_t k = 0; k < skin.joints.size(); ++k) slotOf[skin.joints[k]] = static_cast<uint16_t>(k);
  asset.skins.push_back(std::move(skin));

  MeshPrimitive mesh;
  mesh.name = "rig skin";
  mesh.skin = 0;
  mesh.positions = rig.skinPositions;
  mesh.weights = rig.skinWeights;
  mesh.jointIndices.resize(rig.skinJoints.size());
  for (size_t v = 0; v < rig.skinJoints.size(); ++v) {
    for (int k = 0; k < 4; ++k) {
      const int joint = rig.skinJoints[v][k];
      mesh.jointIndices[v][k] = joint >= 0 ? slotOf[joint] : kNoSlot;
    }
  }
  mesh.indices = rig.skinTriangles;
  asset.meshes.push_back(std::move(mesh));
  return asset;
}

}  // namespace

Status Rig::Validate() const {
  std::vector<std::string> problems;
  size_t more = 0;
  const auto fail = [&](std::string message) {
    if (problems.size() < kMaxReportedProblems)
      problems.push_back(std::move(message));
    else
      ++more;
  };
  const size_t n = names.size();
  if (n == 0) fail("the rig has no joints");
  if (parents.size() != n)
    fail(std::to_string(parents.size()) + " parents for " + std::to_string(n) + " joints");
  if (restLocal.size() != n)
    fail(std::to_string(restLocal.size()) + " rest transforms for " + std::to_string(n) + " joints");
  if (!bindLocal.empty() && bindLocal.size() != n)
    fail(std::to_string(bindLocal.size()) + " bind transforms for " + std::to_string(n) + " joints");
  for (size_t i = 0; i < std::min(n, parents.size()); ++i) {
    if (parents[i] < -1 || parents[i] >= static_cast<int>(i))
      fail("joint " + std::to_string(i) + " '" + names[i] + "': parent " +
           std::to_string(parents[i]) + " does not come before it");
  }
  const auto checkTransforms = [&](const std::vector<Transform>& list, const char* what) {
    for (size_t i = 0; i < list.size(); ++i) {
      const Transform& t = list[i];
      if (!IsFinite(t.translation) || !IsFinite(t.scale) || !IsFinite(t.rotation))
        fail(std::string(what) + " transform of joint " + std::to_string(i) + " is not finite");
    }
  };
  checkTransforms(restLocal, "rest");
  checkTransforms(bindLocal, "bind");

  const size_t vertices = skinPositions.size();
  if (skinJoints.size() != vertices || skinWeights.size() != vertices)
    fail("the skin has " + std::to_string(vertices) + " positions, " +
         std::to_string(skinJoints.size()) + " joint quadruples and " +
         std::to_string(skinWeights.size()) + " weight quadruples (one each per vertex)");
  if (vertices == 0 && !skinTriangles.empty()) fail("skin triangles without skin positions");
  if (skinTriangles.size() % 3 != 0)
    fail("skin triangles: " + std::to_string(skinTriangles.size()) +
         " indices is not a multiple of 3");
  for (size_t i = 0; i < skinTriangles.size(); ++i) {
    if (skinTriangles[i] >= vertices)
      fail("skin triangle index " + std::to_string(i) + " is " + std::to_string(skinTriangles[i]) +
           ", the skin has " + std::to_string(vertices) + " vertices");
  }
  for (size_t v = 0; v < skinJoints.size(); ++v) {
    for (int k = 0; k < 4; ++k) {
      if (skinJoints[v][k] < -1 || skinJoints[v][k] >= static_cast<int>(n))
        fail("skin vertex " + std::to_string(v) + ": joint index " +
             std::to_string(skinJoints[v][k]) + " is not a joint of the rig");
    }
  }
  for (size_t v = 0; v < skinWeights.size(); ++v) {
    if (!Finite4(skinWeights[v])) fail("skin vertex " + std::to_string(v) + ": weights not finite");
  }
  for (int j : skinBoundJoints) {
    if (j < 0 || j >= static_cast<int>(n))
      fail("skin bound joint " + std::to_string(j) + " is not a joint of the rig");
  }
  if (problems.empty()) return Status::Ok();
  std::string message = "rig: " + problems[0];
  for (size_t i = 1; i < problems.size(); ++i) message += "; " + problems[i];
  if (more) message += "; and " + std::to_string(more) + " more";
  return Status::Error(message);
}

Rig RigFromAsset(const Asset& asset) {
  Rig rig;
  rig.names = asset.skeleton.names;
  rig.parents = asset.skeleton.parents;
  rig.restLocal = asset.skeleton.restLocal;
  rig.bindLocal = asset.bindLocal;
  rig.hasHumanoidHint = asset.hasHumanoidHint;
  rig.humanoidHint = asset.humanoidHint;
  if (!asset.skins.empty()) rig.skinBoundJoints = asset.SkinJoints();
  const int n = asset.skeleton.jointCount();
  for (const MeshPrimitive& mesh : asset.meshes) {
    if (mesh.skin < 0) continue;
    const bool skinOk = mesh.skin < static_cast<int>(asset.skins.size());
    const size_t count = mesh.positions.size();
    const bool weighted =
        skinOk && mesh.jointIndices.size() == count && mesh.weights.size() == count;
    const uint32_t base = static_cast<uint32_t>(rig.skinPositions.size());
    for (size_t v = 0; v < count; ++v) {
      rig.skinPositions.push_back(mesh.positions[v]);
      glm::ivec4 joints(-1);
      glm::vec4 weights(0.0f);
      if (weighted) {
        // Calibration ignores what cannot be weighted (a mesh with mismatched arrays or a bad skin
        // index): such vertices keep zero weights and only count for the height.
        const Skin& skin = asset.skins[mesh.skin];
        weights = mesh.weights[v];
        for (int k = 0; k < 4; ++k) {
          const int slot = mesh.jointIndices[v][k];
          const int joint = slot < static_cast<int>(skin.joints.size()) ? skin.joints[slot] : -1;
          joints[k] = joint >= 0 && joint < n ? joint : -1;
        }
      }
      rig.skinJoints.push_back(joints);
      rig.skinWeights.push_back(weights);
    }
    // Whole triangles inside this primitive only (the calibration skips the others).
    for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
      const uint32_t a = mesh.indices[i], b = mesh.indices[i + 1], c = mesh.indices[i + 2];
      if (a >= count || b >= count || c >= count) continue;
      rig.skinTriangles.insert(rig.skinTriangles.end(), {base + a, base + b, base + c});
    }
  }
  return rig;
}

Expected<Asset> AssetFromRig(const Rig& rig) {
  EGOMAP_RETURN_IF_ERROR(rig.Validate());
  return AssetOfValidRig(rig);
}

Expected<Character> BuildCharacter(const Rig& rig, const CharacterOptions& options) {
  EGOMAP_RETURN_IF_ERROR(rig.Validate());
  return BuildCharacter(AssetOfValidRig(rig), options);
}

}  // namespace egomap
