// WriteVrma (VRMC_vrm_animation 1.0) and ExportClip, the one entry the CLI and the WebAssembly
// module write retargeted clips through (docs/io-gltf.md "Export").
//
// A VRMA player (three-vrm-animation, UniVRM) takes each bone's rotation relative to the VRMA's
// rest pose in world axes and puts it on the model's normalised bones, whose rest is the VRM
// T-pose. So the nodes here have identity rest rotations at the character's T-pose joint
// positions, turned to face +Z, and a key is worldRotation(t) * worldRotationTPose^-1 in those
// axes. The T-pose is the rest with the arms swung straight out to the sides (an A-pose rest
// otherwise carries its A-to-T offset into every key; docs/io-gltf.md "Export").
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "io/gltf_internal.h"

namespace egomap {
namespace {

using gltf::json;

bool IsArmBone(HumanBone b) {
  return b == HumanBone::kLeftUpperArm || b == HumanBone::kLeftLowerArm ||
         b == HumanBone::kLeftHand || b == HumanBone::kRightUpperArm ||
         b == HumanBone::kRightLowerArm || b == HumanBone::kRightHand;
}

bool IsLeft(HumanBone b) {
  return b == HumanBone::kLeftUpperArm || b == HumanBone::kLeftLowerArm ||
         b == HumanBone::kLeftHand;
}

// Each bone's world swing from the rest to the VRM T-pose: an arm bone turns its canonical axis
// (character.h) to the character's side by the shortest arc, after its parent's swing; every
// other bone moves rigidly with its parent (the hips with nothing).
std::vector<glm::quat> TPoseSwings(const Character& character, const std::vector<HumanBone>& bones,
                                   const std::vector<int>& parentNode) {
  const glm::vec3 up = glm::normalize(character.upWorld);
  const glm::vec3 left = glm::normalize(glm::cross(up, glm::normalize(character.forwardWorld)));
  std::vector<glm::quat> swing(bones.size(), glm::quat(1, 0, 0, 0));
  for (size_t k = 1; k < bones.size(); ++k) {
    const glm::quat parentSwing = swing[static_cast<size_t>(parentNode[k])];
    if (!IsArmBone(bones[k])) {
      swing[k] = parentSwing;
      continue;
    }
    const int b = Index(bones[k]);
    const glm::quat canonicalRest =
        RotationOf(character.restGlobal[character.humanoid.joint[b]]) * character.jointToCanonical[b];
    const glm::vec3 axis = parentSwing * (canonicalRest * glm::vec3(0, 1, 0));
    swing[k] = glm::normalize(RotationBetween(axis, IsLeft(bones[k]) ? left : -left) * parentSwing);
  }
  return swing;
}

}  // namespace

Expected<std::vector<uint8_t>> WriteVrma(const Character& character, const AnimationClip& clip) {
  const Skeleton& skeleton = character.skeleton;
  const int n = skeleton.jointCount();
  if (character.restGlobal.size() != static_cast<size_t>(n))
    return Status::Error("WriteVrma: the character's rest pose does not match its skeleton");
  // Bones of the VRMA, parents before children (HumanBone order is a topological order).
  std::vector<int> boneOfJoint(static_cast<size_t>(n), -1);
  std::vector<HumanBone> bones;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int joint = character.humanoid.joint[b];
    if (joint < 0 || joint >= n) continue;
    boneOfJoint[joint] = static_cast<int>(bones.size());
    bones.push_back(static_cast<HumanBone>(b));
  }
  if (bones.empty() || bones[0] != HumanBone::kHips)
    return Status::Error("WriteVrma: the character has no hips");
  std::vector<int> parentNode(bones.size(), -1);
  for (size_t k = 1; k < bones.size(); ++k) {
    int p = skeleton.parents[character.humanoid[bones[k]]];
    while (p >= 0 && boneOfJoint[p] < 0) p = skeleton.parents[p];
    if (p < 0) return Status::Error(std::string("WriteVrma: bone ") + HumanBoneName(bones[k]) +
                                    " is not below the hips");
    parentNode[k] = boneOfJoint[p];
  }
  // Facing: the character's up and forward become +Y and +Z (VRM 1.0 axes).
  const glm::quat facing =
      glm::inverse(FrameFromAxes(glm::normalize(character.upWorld),
                                 glm::normalize(character.forwardWorld)));
  // The T-pose: joint positions by forward kinematics of the swings, and each bone's inverse
  // world rotation there.
  const std::vector<glm::quat> swing = TPoseSwings(character, bones, parentNode);
  std::vector<glm::vec3> restPosition(bones.size());
  std::vector<glm::quat> restRotationInverse(bones.size());
  for (size_t k = 0; k < bones.size(); ++k) {
    const glm::mat4& g = character.restGlobal[character.humanoid[bones[k]]];
    if (parentNode[k] < 0) {
      restPosition[k] = facing * PositionOf(g);
    } else {
      const size_t p = static_cast<size_t>(parentNode[k]);
      const glm::vec3 offsetRest =
          PositionOf(g) - PositionOf(character.restGlobal[character.humanoid[bones[p]]]);
      restPosition[k] = restPosition[p] + facing * (swing[p] * offsetRest);
    }
    restRotationInverse[k] = glm::inverse(swing[k] * RotationOf(g));
  }

  // Keys at the clip's frame rate over [0, duration].
  const int frames = clip.frameCount();
  if (!(clip.frameRate > 0.0f) || frames < 1)
    return Status::Error("WriteVrma: the clip has no frame rate");
  AnimationClip out;
  out.name = clip.name;
  out.frameRate = clip.frameRate;
  out.tracks.resize(bones.size() + 1);
  for (size_t k = 0; k < bones.size(); ++k) {
    out.tracks[k].joint = static_cast<int>(k);
    out.tracks[k].path = TrackPath::kRotation;
  }
  Track& hipsTranslation = out.tracks.back();
  hipsTranslation.joint = 0;
  hipsTranslation.path = TrackPath::kTranslation;
  std::vector<Transform> local(static_cast<size_t>(n));
  std::vector<glm::mat4> global(static_cast<size_t>(n));
  std::vector<glm::quat> normalizedWorld(bones.size());
  for (int f = 0; f < frames; ++f) {
    const float time = std::min(static_cast<float>(f) / clip.frameRate, clip.duration);
    EGOMAP_RETURN_IF_ERROR(SampleClip(skeleton, clip, time, local));
    EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(skeleton, local, global));
    for (size_t k = 0; k < bones.size(); ++k) {
      const glm::mat4& g = global[character.humanoid[bones[k]]];
      normalizedWorld[k] = facing * RotationOf(g) * restRotationInverse[k] * glm::inverse(facing);
      glm::quat q = parentNode[k] < 0 ? normalizedWorld[k]
                                      : glm::inverse(normalizedWorld[parentNode[k]]) *
                                            normalizedWorld[k];
      q = glm::normalize(q);
      Track& track = out.tracks[k];
      if (!track.values.empty()) {
        const glm::vec4& last = track.values.back();
        q = SameHemisphere(q, glm::quat(last.w, last.x, last.y, last.z));
      }
      track.times.push_back(time);
      track.values.push_back(glm::vec4(q.x, q.y, q.z, q.w));
    }
    hipsTranslation.times.push_back(time);
    hipsTranslation.values.push_back(
        glm::vec4(facing * PositionOf(global[character.humanoid[HumanBone::kHips]]), 0.0f));
  }
  out.duration = out.tracks[0].times.back();

  json nodes = json::array();
  json humanBones = json::object();
  for (size_t k = 0; k < bones.size(); ++k) {
    const glm::vec3 t =
        parentNode[k] < 0 ? restPosition[k] : restPosition[k] - restPosition[parentNode[k]];
    nodes.push_back({{"name", HumanBoneName(bones[k])}, {"translation", gltf::Array(&t.x, 3)}});
    humanBones[HumanBoneName(bones[k])] = {{"node", k}};
  }
  for (size_t k = 1; k < bones.size(); ++k) {
    json& parent = nodes[parentNode[k]];
    if (!parent.contains("children")) parent["children"] = json::array();
    parent["children"].push_back(k);
  }
  gltf::BinBuilder bin;
  json animations = json::array();
  std::map<std::vector<float>, int> inputs;
  std::vector<int> nodeOfJoint(bones.size());
  for (size_t k = 0; k < bones.size(); ++k) nodeOfJoint[k] = static_cast<int>(k);
  Status st = gltf::WriteClip(out, 0, nodeOfJoint, &bin, &inputs, &animations);
  if (!st.ok()) return Status::Error("WriteVrma: " + st.message());

  json root;
  root["asset"] = {{"version", "2.0"}, {"generator", "egomap"}};
  root["scene"] = 0;
  root["scenes"] = json::array({{{"nodes", json::array({0})}}});
  root["nodes"] = std::move(nodes);
  root["animations"] = std::move(animations);
  root["extensionsUsed"] = json::array({"VRMC_vrm_animation"});
  root["extensions"]["VRMC_vrm_animation"] = {{"specVersion", "1.0"},
                                              {"humanoid", {{"humanBones", humanBones}}}};
  while (bin.bin().size() % 4 != 0) bin.bin().push_back(0);
  root["buffers"] = json::array({{{"byteLength", bin.bin().size()}}});
  root["bufferViews"] = std::move(bin.views());
  root["accessors"] = std::move(bin.accessors());
  auto glb = gltf::AssembleGlb(root.dump(-1, ' ', false, json::error_handler_t::replace),
                               std::move(bin.bin()));
  if (!glb.ok()) return Status::Error("WriteVrma: " + glb.message());
  return glb;
}

Expected<ExportedFiles> ExportClip(const Asset& targetAsset, const Character& target,
                                   const AnimationClip& clip, OutputFormat format,
                                   const ExportOptions& options) {
  if (targetAsset.skeleton.jointCount() != target.skeleton.jointCount())
    return Status::Error("export: the character was not built from this asset");
  ExportedFiles files;
  switch (format) {
    case OutputFormat::kVrma: {
      auto bytes = WriteVrma(target, clip);
      if (!bytes.ok()) return bytes.status();
      files.bytes = std::move(*bytes);
      return files;
    }
    case OutputFormat::kBvh: {
      auto text = WriteBvh(target.skeleton, clip, options.bvhUnitScale);
      if (!text.ok()) return text.status();
      files.bytes.assign(text->begin(), text->end());
      return files;
    }
    default:
      return ExportGltf(targetAsset, {clip}, format, options);
  }
}

}  // namespace egomap
