// Builds a Character: humanoid mapping, rest pose, canonical bone frames, height and calibration.
#include "egomap/character.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "engine/calibration.h"

namespace egomap {
namespace {

// Bone whose position the canonical frame's primary axis starts from, and the one it points to
// (docs/choices.md "Canonical frame"): toward the canonical child; hands/feet/toes/head take their
// parent segment's direction so the frame is defined without fingers or toes.
struct PrimaryAxis {
  HumanBone from;
  HumanBone to;
};

PrimaryAxis PrimaryAxisOf(HumanBone b) {
  using H = HumanBone;
  switch (b) {
    case H::kHips: return {H::kHips, H::kSpine};
    case H::kSpine: return {H::kSpine, H::kChest};
    case H::kChest: return {H::kChest, H::kNeck};
    case H::kUpperChest: return {H::kUpperChest, H::kNeck};
    case H::kNeck: return {H::kNeck, H::kHead};
    case H::kHead: return {H::kNeck, H::kHead};
    case H::kLeftShoulder: return {H::kLeftShoulder, H::kLeftUpperArm};
    case H::kLeftUpperArm: return {H::kLeftUpperArm, H::kLeftLowerArm};
    case H::kLeftLowerArm: return {H::kLeftLowerArm, H::kLeftHand};
    case H::kLeftHand: return {H::kLeftLowerArm, H::kLeftHand};
    case H::kRightShoulder: return {H::kRightShoulder, H::kRightUpperArm};
    case H::kRightUpperArm: return {H::kRightUpperArm, H::kRightLowerArm};
    case H::kRightLowerArm: return {H::kRightLowerArm, H::kRightHand};
    case H::kRightHand: return {H::kRightLowerArm, H::kRightHand};
    case H::kLeftUpperLeg: return {H::kLeftUpperLeg, H::kLeftLowerLeg};
    case H::kLeftLowerLeg: return {H::kLeftLowerLeg, H::kLeftFoot};
    case H::kLeftFoot: return {H::kLeftLowerLeg, H::kLeftFoot};
    case H::kLeftToes: return {H::kLeftLowerLeg, H::kLeftFoot};
    case H::kRightUpperLeg: return {H::kRightUpperLeg, H::kRightLowerLeg};
    case H::kRightLowerLeg: return {H::kRightLowerLeg, H::kRightFoot};
    case H::kRightFoot: return {H::kRightLowerLeg, H::kRightFoot};
    case H::kRightToes: return {H::kRightLowerLeg, H::kRightFoot};
    default: return {H::kHips, H::kSpine};
  }
}

// Share of the standing height at which a rig's head joint sits (base of the skull), used only
// for skeleton-only characters (docs/choices.md "Height").
constexpr float kHeadJointHeightRatio = 0.93f;

}  // namespace

void ComputeHumanoidPose(const CharacterRig& character, Span<const glm::mat4> globalWorld,
                         HumanoidPose* out) {
  // The bones' matrix rotations all at once (RotationsOf, bit for bit RotationOf).
  std::array<const glm::mat4*, kHumanBoneCount> matrices;
  for (int b = 0; b < kHumanBoneCount; ++b) matrices[b] = &globalWorld[character.resolvedJoint[b]];
  std::array<glm::quat, kHumanBoneCount> rotations;
  RotationsOf(matrices.data(), kHumanBoneCount, rotations.data());
  for (int b = 0; b < kHumanBoneCount; ++b) {
    out->positionWorld[b] = PositionOf(*matrices[b]);
    out->rotationWorld[b] = glm::normalize(rotations[b] * character.jointToCanonical[b]);
  }
}

namespace {

glm::vec3 RestPositionOf(const CharacterRig& c, HumanBone b) {
  return PositionOf(c.restGlobal[c.resolvedJoint[Index(b)]]);
}

// The humanoid map, and every bone resolved to a joint.
Status MapBones(const Asset& asset, const CharacterOptions& options, CharacterRig* c) {
  std::vector<int> candidates;
  if (!asset.skins.empty()) candidates = asset.SkinJoints();
  auto mapped = MapHumanoid(c->skeleton, asset.hasHumanoidHint ? &asset.humanoidHint : nullptr,
                            options.mapping, candidates);
  if (!mapped.ok()) return mapped.status();
  c->humanoid = *mapped;

  // Optional bones resolve to their required parent's joint so every pose slot is defined.
  for (int b = 0; b < kHumanBoneCount; ++b) {
    HumanBone bone = static_cast<HumanBone>(b);
    int joint = c->humanoid[bone];
    HumanBone up = bone;
    while (joint < 0 && up != HumanBone::kCount) {
      up = RequiredParent(up);
      if (up != HumanBone::kCount) joint = c->humanoid[up];
    }
    if (joint < 0) return Status::Error(std::string("not a humanoid: missing ") + HumanBoneName(bone));
    c->resolvedJoint[b] = joint;
  }
  return Status::Ok();
}

// The rest pose (the skin's bind pose when asked and there is one) and its world matrices.
Status RestPose(const Asset& asset, const CharacterOptions& options, CharacterRig* c) {
  const int n = c->skeleton.jointCount();
  const bool useBind = options.useBindPose && !asset.skins.empty() &&
                       asset.bindLocal.size() == static_cast<size_t>(n);
  c->restLocal = useBind ? asset.bindLocal : c->skeleton.restLocal;
  c->restGlobal.resize(n);
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(c->skeleton, c->restLocal, c->restGlobal));
  for (const glm::mat4& m : c->restGlobal)
    if (!IsFinite(m)) return Status::Error("the rest pose has non-finite joint transforms");
  return Status::Ok();
}

// The body frame at rest and every bone's canonical frame, then the rest humanoid pose.
Status CanonicalFrames(CharacterRig* c) {
  // Body frame at rest: left from the shoulders and hips, up is the world's +Y (glTF and our BVH
  // loader are Y-up), forward = left x up.
  glm::vec3 left =
      (RestPositionOf(*c, HumanBone::kLeftUpperArm) - RestPositionOf(*c, HumanBone::kRightUpperArm)) +
      (RestPositionOf(*c, HumanBone::kLeftUpperLeg) - RestPositionOf(*c, HumanBone::kRightUpperLeg));
  left.y = 0.0f;
  if (glm::length(left) < 1e-6f)
    return Status::Error("not a humanoid: left and right limbs are at the same place in the rest pose");
  left = glm::normalize(left);
  c->upWorld = glm::vec3(0, 1, 0);
  c->forwardWorld = glm::normalize(glm::cross(left, c->upWorld));

  for (int b = 0; b < kHumanBoneCount; ++b) {
    PrimaryAxis axis = PrimaryAxisOf(static_cast<HumanBone>(b));
    glm::vec3 primary = RestPositionOf(*c, axis.to) - RestPositionOf(*c, axis.from);
    if (glm::length(primary) < 1e-6f) {
      // Coincident joints (zero-length bone): the trunk's up, or the limb's parent direction.
      PrimaryAxis parentAxis = PrimaryAxisOf(RequiredParent(static_cast<HumanBone>(b)) == HumanBone::kCount
                                                 ? HumanBone::kHips
                                                 : RequiredParent(static_cast<HumanBone>(b)));
      primary = RestPositionOf(*c, parentAxis.to) - RestPositionOf(*c, parentAxis.from);
      if (glm::length(primary) < 1e-6f) primary = c->upWorld;
    }
    glm::quat canonicalRest = FrameFromAxes(glm::normalize(primary), c->forwardWorld);
    glm::quat jointRest = RotationOf(c->restGlobal[c->resolvedJoint[b]]);
    c->jointToCanonical[b] = glm::normalize(glm::inverse(jointRest) * canonicalRest);
  }
  ComputeHumanoidPose(*c, c->restGlobal, &c->restPose);
  return Status::Ok();
}

// Every bone's rest length; a limb with a zero-length bone is refused.
Status SegmentLengths(CharacterRig* c) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    HumanBone parent = RequiredParent(static_cast<HumanBone>(b));
    c->segmentLength[b] = parent == HumanBone::kCount
                              ? 0.0f
                              : glm::length(c->restPose.positionWorld[b] -
                                            c->restPose.positionWorld[Index(parent)]);
  }
  // Zero-length limb bones (e.g. the elbow on the shoulder): the analytic limb IK needs both
  // bones, so say so here instead of failing every frame (docs/hardening.md).
  const HumanBone kLimbs[4][3] = {
      {HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm, HumanBone::kLeftHand},
      {HumanBone::kRightUpperArm, HumanBone::kRightLowerArm, HumanBone::kRightHand},
      {HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot},
      {HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, HumanBone::kRightFoot}};
  for (const auto& limb : kLimbs) {
    const float reach = c->segmentLength[Index(limb[1])] + c->segmentLength[Index(limb[2])];
    for (int k = 1; k < 3; ++k) {
      if (!(c->segmentLength[Index(limb[k])] > 1e-3f * reach))
        return Status::Error(std::string("zero-length bone: ") + HumanBoneName(limb[k - 1]) +
                             " -> " + HumanBoneName(limb[k]) + " is " +
                             std::to_string(c->segmentLength[Index(limb[k])]) +
                             " m long in the rest pose (the joints coincide); the limb IK needs "
                             "both bones of every limb");
    }
  }
  return Status::Ok();
}

// Floor and height: from the skin when there is one, else from the joints.
Status FloorAndHeight(const Asset& asset, CharacterRig* c) {
  float minY = 1e30f, maxY = -1e30f;
  bool haveVertices = false;
  for (const MeshPrimitive& p : asset.meshes) {
    if (p.skin < 0) continue;
    for (const glm::vec3& v : p.positions) {
      minY = std::min(minY, v.y);
      maxY = std::max(maxY, v.y);
      haveVertices = true;
    }
  }
  const float headY = RestPositionOf(*c, HumanBone::kHead).y;
  if (haveVertices && maxY > headY) {
    c->floorY = minY;
    c->floorFromSkin = true;
    c->height = maxY - minY;
  } else {
    float lowest = 1e30f;
    for (HumanBone b : {HumanBone::kLeftFoot, HumanBone::kRightFoot, HumanBone::kLeftToes,
                        HumanBone::kRightToes})
      lowest = std::min(lowest, RestPositionOf(*c, b).y);
    c->floorY = std::min(0.0f, lowest);
    c->height = (headY - c->floorY) / kHeadJointHeightRatio;
  }
  c->hipsHeight = RestPositionOf(*c, HumanBone::kHips).y - c->floorY;
  if (!(c->height > 0.0f) || !(c->hipsHeight > 0.0f))
    return Status::Error("not a humanoid: the head or the hips are not above the floor in the rest pose");
  return Status::Ok();
}

}  // namespace

Expected<CharacterRig> BuildCharacterRig(const Asset& asset, const CharacterOptions& options) {
  CharacterRig c;
  c.name = options.name.empty() ? std::string("character") : options.name;
  c.skeleton = asset.skeleton;
  if (c.skeleton.jointCount() == 0) return Status::Error("not a humanoid: the file has no joints");
  EGOMAP_RETURN_IF_ERROR(MapBones(asset, options, &c));
  EGOMAP_RETURN_IF_ERROR(RestPose(asset, options, &c));
  EGOMAP_RETURN_IF_ERROR(CanonicalFrames(&c));
  EGOMAP_RETURN_IF_ERROR(SegmentLengths(&c));
  EGOMAP_RETURN_IF_ERROR(FloorAndHeight(asset, &c));
  return c;
}

Expected<Character> BuildCharacter(const Asset& asset, const CharacterOptions& options) {
  Expected<CharacterRig> rig = BuildCharacterRig(asset, options);
  if (!rig.ok()) return rig.status();
  CalibrateBodySurface calibrate;
  calibrate.rig = &*rig;
  calibrate.skin = &asset;
  calibrate.calibration = options.calibration;
  calibrate.surfacePoints = options.surfacePoints;
  calibrate.metresPerUnit = asset.unitScale;
  calibrate.measurements = options.measurements;
  calibrate.fitTrunkFaces = options.fitTrunkFaces;
  Expected<BodySurfaceCalibration> surface = calibrate.Run();
  if (!surface.ok()) return surface.status();
  Character c;
  static_cast<CharacterRig&>(c) = std::move(*rig);
  c.surface = std::move(*surface);
  return c;
}

}  // namespace egomap
