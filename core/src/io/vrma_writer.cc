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

namespace {

// The VRMA's bones: every mapped humanoid bone, parents before children (HumanBone order is a
// topological order), each with its nearest mapped ancestor as parent node.
struct VrmaBones {
  std::vector<HumanBone> bones;
  std::vector<int> parentNode;
};

Expected<VrmaBones> CollectVrmaBones(const Character& character) {
  const Skeleton& skeleton = character.skeleton;
  const int n = skeleton.jointCount();
  VrmaBones out;
  std::vector<int> boneOfJoint(static_cast<size_t>(n), -1);
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int joint = character.humanoid.joint[b];
    if (joint < 0 || joint >= n) continue;
    boneOfJoint[joint] = static_cast<int>(out.bones.size());
    out.bones.push_back(static_cast<HumanBone>(b));
  }
  if (out.bones.empty() || out.bones[0] != HumanBone::kHips)
    return Status::Error("WriteVrma: the character has no hips");
  out.parentNode.assign(out.bones.size(), -1);
  for (size_t k = 1; k < out.bones.size(); ++k) {
    int p = skeleton.parents[character.humanoid[out.bones[k]]];
    while (p >= 0 && boneOfJoint[p] < 0) p = skeleton.parents[p];
    if (p < 0) return Status::Error(std::string("WriteVrma: bone ") + HumanBoneName(out.bones[k]) +
                                    " is not below the hips");
    out.parentNode[k] = boneOfJoint[p];
  }
  return out;
}

// The T-pose in VRM axes: joint positions by forward kinematics of the swings, and each bone's
// inverse world rotation there.
struct VrmaRest {
  std::vector<glm::vec3> position;
  std::vector<glm::quat> rotationInverse;
};

VrmaRest TPoseRest(const Character& character, const VrmaBones& v, const glm::quat& facing) {
  const std::vector<glm::quat> swing = TPoseSwings(character, v.bones, v.parentNode);
  VrmaRest rest;
  rest.position.resize(v.bones.size());
  rest.rotationInverse.resize(v.bones.size());
  for (size_t k = 0; k < v.bones.size(); ++k) {
    const glm::mat4& g = character.restGlobal[character.humanoid[v.bones[k]]];
    if (v.parentNode[k] < 0) {
      rest.position[k] = facing * PositionOf(g);
    } else {
      const size_t p = static_cast<size_t>(v.parentNode[k]);
      const glm::vec3 offsetRest =
          PositionOf(g) - PositionOf(character.restGlobal[character.humanoid[v.bones[p]]]);
      rest.position[k] = rest.position[p] + facing * (swing[p] * offsetRest);
    }
    rest.rotationInverse[k] = glm::inverse(swing[k] * RotationOf(g));
  }
  return rest;
}

// The keys at the clip's frame rate over [0, duration]: one rotation track per bone, relative to
// its parent bone, and the hips' translation (the last track).
Expected<AnimationClip> VrmaKeys(const Character& character, const AnimationClip& clip,
                                 const VrmaBones& v, const VrmaRest& rest,
                                 const glm::quat& facing) {
  const Skeleton& skeleton = character.skeleton;
  const size_t n = static_cast<size_t>(skeleton.jointCount());
  const int frames = clip.frameCount();
  if (!(clip.frameRate > 0.0f) || frames < 1)
    return Status::Error("WriteVrma: the clip has no frame rate");
  AnimationClip out;
  out.name = clip.name;
  out.frameRate = clip.frameRate;
  out.tracks.resize(v.bones.size() + 1);
  for (size_t k = 0; k < v.bones.size(); ++k) {
    out.tracks[k].joint = static_cast<int>(k);
    out.tracks[k].path = TrackPath::kRotation;
  }
  Track& hipsTranslation = out.tracks.back();
  hipsTranslation.joint = 0;
  hipsTranslation.path = TrackPath::kTranslation;
  std::vector<Transform> local(n);
  std::vector<glm::mat4> global(n);
  std::vector<glm::quat> normalizedWorld(v.bones.size());
  for (int f = 0; f < frames; ++f) {
    const float time = std::min(static_cast<float>(f) / clip.frameRate, clip.duration);
    EGOMAP_RETURN_IF_ERROR(SampleClip(skeleton, clip, time, local));
    EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(skeleton, local, global));
    for (size_t k = 0; k < v.bones.size(); ++k) {
      const glm::mat4& g = global[character.humanoid[v.bones[k]]];
      normalizedWorld[k] = facing * RotationOf(g) * rest.rotationInverse[k] * glm::inverse(facing);
      glm::quat q = v.parentNode[k] < 0 ? normalizedWorld[k]
                                        : glm::inverse(normalizedWorld[v.parentNode[k]]) *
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
  return out;
}

// The glTF document: the bone nodes at their T-pose offsets, the clip, VRMC_vrm_animation.
Expected<std::vector<uint8_t>> AssembleVrma(const VrmaBones& v, const VrmaRest& rest,
                                            const AnimationClip& keys) {
  json nodes = json::array();
  json humanBones = json::object();
  for (size_t k = 0; k < v.bones.size(); ++k) {
    const glm::vec3 t = v.parentNode[k] < 0 ? rest.position[k]
                                            : rest.position[k] - rest.position[v.parentNode[k]];
    nodes.push_back({{"name", HumanBoneName(v.bones[k])}, {"translation", gltf::Array(&t.x, 3)}});
    humanBones[HumanBoneName(v.bones[k])] = {{"node", k}};
  }
  for (size_t k = 1; k < v.bones.size(); ++k) {
    json& parent = nodes[v.parentNode[k]];
    if (!parent.contains("children")) parent["children"] = json::array();
    parent["children"].push_back(k);
  }
  gltf::BinBuilder bin;
  json animations = json::array();
  std::map<std::vector<float>, int> inputs;
  std::vector<int> nodeOfJoint(v.bones.size());
  for (size_t k = 0; k < v.bones.size(); ++k) nodeOfJoint[k] = static_cast<int>(k);
  Status st = gltf::WriteClip(keys, 0, nodeOfJoint, &bin, &inputs, &animations);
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

}  // namespace

Expected<std::vector<uint8_t>> WriteVrma(const Character& character, const AnimationClip& clip) {
  if (character.restGlobal.size() != static_cast<size_t>(character.skeleton.jointCount()))
    return Status::Error("WriteVrma: the character's rest pose does not match its skeleton");
  Expected<VrmaBones> bones = CollectVrmaBones(character);
  if (!bones.ok()) return bones.status();
  // Facing: the character's up and forward become +Y and +Z (VRM 1.0 axes).
  const glm::quat facing =
      glm::inverse(FrameFromAxes(glm::normalize(character.upWorld),
                                 glm::normalize(character.forwardWorld)));
  const VrmaRest rest = TPoseRest(character, *bones, facing);
  Expected<AnimationClip> keys = VrmaKeys(character, clip, *bones, rest, facing);
  if (!keys.ok()) return keys.status();
  return AssembleVrma(*bones, rest, *keys);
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
