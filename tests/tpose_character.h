// A hand-built T-pose adult (1.75 m, facing +Z, Y up, left = +X) and a synthetic skinned body
// for the body surface and calibration tests, so they do not depend on the loaders or on
// BuildCharacter.
#pragma once
#include <cmath>
#include <glm/gtc/constants.hpp>
#include <vector>

#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/humanoid.h"

namespace egomap::test {

inline glm::vec3 TPosePosition(HumanBone b) {
  switch (b) {
    case HumanBone::kHips:
      return {0, 0.95f, 0};
    case HumanBone::kSpine:
      return {0, 1.05f, 0};
    case HumanBone::kChest:
      return {0, 1.22f, 0};
    case HumanBone::kUpperChest:
      return {0, 1.35f, 0};
    case HumanBone::kNeck:
      return {0, 1.50f, 0};
    case HumanBone::kHead:
      return {0, 1.60f, 0};
    case HumanBone::kLeftShoulder:
      return {0.04f, 1.45f, 0};
    case HumanBone::kLeftUpperArm:
      return {0.18f, 1.45f, 0};
    case HumanBone::kLeftLowerArm:
      return {0.46f, 1.45f, 0};
    case HumanBone::kLeftHand:
      return {0.72f, 1.45f, 0};
    case HumanBone::kRightShoulder:
      return {-0.04f, 1.45f, 0};
    case HumanBone::kRightUpperArm:
      return {-0.18f, 1.45f, 0};
    case HumanBone::kRightLowerArm:
      return {-0.46f, 1.45f, 0};
    case HumanBone::kRightHand:
      return {-0.72f, 1.45f, 0};
    case HumanBone::kLeftUpperLeg:
      return {0.09f, 0.92f, 0};
    case HumanBone::kLeftLowerLeg:
      return {0.09f, 0.50f, 0};
    case HumanBone::kLeftFoot:
      return {0.09f, 0.08f, 0};
    case HumanBone::kLeftToes:
      return {0.09f, 0.02f, 0.12f};
    case HumanBone::kRightUpperLeg:
      return {-0.09f, 0.92f, 0};
    case HumanBone::kRightLowerLeg:
      return {-0.09f, 0.50f, 0};
    case HumanBone::kRightFoot:
      return {-0.09f, 0.08f, 0};
    case HumanBone::kRightToes:
      return {-0.09f, 0.02f, 0.12f};
    case HumanBone::kCount:
      break;
  }
  return {0, 0, 0};
}

// The skeleton parent of each bone in this hand-built rig (upperChest and shoulders present).
inline HumanBone TPoseParent(HumanBone b) {
  switch (b) {
    case HumanBone::kNeck:
      return HumanBone::kUpperChest;
    case HumanBone::kLeftShoulder:
    case HumanBone::kRightShoulder:
      return HumanBone::kUpperChest;
    case HumanBone::kLeftUpperArm:
      return HumanBone::kLeftShoulder;
    case HumanBone::kRightUpperArm:
      return HumanBone::kRightShoulder;
    default:
      return RequiredParent(b);
  }
}

// Canonical frame at rest (character.h): +Y along the bone, +Z forward.
inline glm::quat TPoseCanonicalRotation(HumanBone b) {
  const glm::vec3 forward(0, 0, 1);
  switch (b) {
    case HumanBone::kLeftShoulder:
    case HumanBone::kLeftUpperArm:
    case HumanBone::kLeftLowerArm:
    case HumanBone::kLeftHand:
      return FrameFromAxes({1, 0, 0}, forward);
    case HumanBone::kRightShoulder:
    case HumanBone::kRightUpperArm:
    case HumanBone::kRightLowerArm:
    case HumanBone::kRightHand:
      return FrameFromAxes({-1, 0, 0}, forward);
    case HumanBone::kLeftUpperLeg:
    case HumanBone::kLeftLowerLeg:
    case HumanBone::kLeftFoot:
    case HumanBone::kRightUpperLeg:
    case HumanBone::kRightLowerLeg:
    case HumanBone::kRightFoot:
      return FrameFromAxes({0, -1, 0}, forward);
    case HumanBone::kLeftToes:
    case HumanBone::kRightToes:
      return FrameFromAxes({0, -0.06f, 0.12f}, {0, 1, 0});
    default:
      return glm::quat(1, 0, 0, 0);
  }
}

inline HumanoidPose TPosePose() {
  HumanoidPose pose;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    pose.positionWorld[b] = TPosePosition(static_cast<HumanBone>(b));
    pose.rotationWorld[b] = TPoseCanonicalRotation(static_cast<HumanBone>(b));
  }
  return pose;
}

// One joint per canonical bone, in HumanBone order (parents come first), joint rotations identity.
inline Character TPoseCharacter() {
  Character c;
  c.name = "tpose-adult";
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone bone = static_cast<HumanBone>(b);
    const HumanBone parent = b == 0 ? HumanBone::kCount : TPoseParent(bone);
    c.skeleton.names.push_back(HumanBoneName(bone));
    c.skeleton.parents.push_back(parent == HumanBone::kCount ? -1 : Index(parent));
    Transform local;
    local.translation =
        TPosePosition(bone) - (parent == HumanBone::kCount ? glm::vec3(0) : TPosePosition(parent));
    c.skeleton.restLocal.push_back(local);
    c.skeleton.sourceIndex.push_back(b);
    c.humanoid.joint[b] = b;
    c.resolvedJoint[b] = b;
    c.restLocal.push_back(local);
    glm::mat4 global(1.0f);
    global[3] = glm::vec4(TPosePosition(bone), 1.0f);
    c.restGlobal.push_back(global);
    c.jointToCanonical[b] = TPoseCanonicalRotation(bone);
    const HumanBone required = RequiredParent(bone);
    c.segmentLength[b] = required == HumanBone::kCount
                             ? 0.0f
                             : glm::length(TPosePosition(bone) - TPosePosition(required));
  }
  c.restPose = TPosePose();
  c.forwardWorld = {0, 0, 1};
  c.upWorld = {0, 1, 0};
  c.height = 1.755f;
  c.hipsHeight = 0.95f;
  c.floorY = 0.0f;
  return c;
}

// Synthetic skin for TPoseCharacter: limb cylinders of the given radii (weight 1 on the segment's
// start joint), an elliptic trunk cylinder (half width 0.16, half depth `bellyHalfDepth`) split
// between hips / spine / chest / upperChest by height, a neck cylinder and an ellipsoid head.
struct SyntheticSkinOptions {
  float upperArmRadius = 0.045f, lowerArmRadius = 0.035f;
  float upperLegRadius = 0.075f, lowerLegRadius = 0.05f;
  float bellyHalfDepth = 0.11f;
  bool withArms = true;
};

class SkinBuilder {
 public:
  explicit SkinBuilder(MeshPrimitive* mesh) : mesh_(mesh) {}
  // A tube of `rings` x `sides` vertices; position(ring, side) and the joint of each ring.
  template <class PositionFn, class JointFn>
  void Tube(int rings, int sides, PositionFn position, JointFn joint, bool capStart, bool capEnd) {
    const uint32_t base = static_cast<uint32_t>(mesh_->positions.size());
    for (int r = 0; r < rings; ++r)
      for (int s = 0; s < sides; ++s) Add(position(r, s), joint(r));
    for (int r = 0; r + 1 < rings; ++r)
      for (int s = 0; s < sides; ++s) {
        const uint32_t a = base + r * sides + s, b = base + r * sides + (s + 1) % sides;
        const uint32_t c = a + sides, d = b + sides;
        mesh_->indices.insert(mesh_->indices.end(), {a, b, d, a, d, c});
      }
    if (capStart) Cap(base, sides);
    if (capEnd) Cap(base + (rings - 1) * sides, sides);
  }

 private:
  void Add(const glm::vec3& p, int joint) {
    mesh_->positions.push_back(p);
    mesh_->jointIndices.push_back(glm::u16vec4(joint, 0, 0, 0));
    mesh_->weights.push_back(glm::vec4(1, 0, 0, 0));
  }
  void Cap(uint32_t ringStart, int sides) {
    glm::vec3 centre(0.0f);
    int joint = mesh_->jointIndices[ringStart].x;
    for (int s = 0; s < sides; ++s) centre += mesh_->positions[ringStart + s];
    centre /= static_cast<float>(sides);
    const uint32_t c = static_cast<uint32_t>(mesh_->positions.size());
    Add(centre, joint);
    for (int s = 0; s < sides; ++s)
      mesh_->indices.insert(mesh_->indices.end(),
                            {c, ringStart + s, ringStart + static_cast<uint32_t>((s + 1) % sides)});
  }
  MeshPrimitive* mesh_;
};

inline Asset SyntheticSkinnedAsset(const Character& c, const SyntheticSkinOptions& o = {}) {
  Asset asset;
  asset.skeleton = c.skeleton;
  asset.bindLocal = c.restLocal;
  Skin skin;
  skin.name = "body";
  for (int j = 0; j < c.skeleton.jointCount(); ++j) {
    skin.joints.push_back(j);
    skin.inverseBindMatrices.push_back(glm::inverse(c.restGlobal[j]));
  }
  asset.skins.push_back(skin);
  MeshPrimitive mesh;
  mesh.name = "body";
  mesh.skin = 0;
  SkinBuilder builder(&mesh);
  const float twoPi = glm::two_pi<float>();
  // Limb tubes, extended 2 cm past both joints so rays at the joints meet them.
  struct Limb {
    HumanBone start, end;
    float radius;
  };
  std::vector<Limb> limbs = {
      {HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, o.upperLegRadius},
      {HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot, o.lowerLegRadius},
      {HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, o.upperLegRadius},
      {HumanBone::kRightLowerLeg, HumanBone::kRightFoot, o.lowerLegRadius}};
  if (o.withArms) {
    limbs.push_back({HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm, o.upperArmRadius});
    limbs.push_back({HumanBone::kLeftLowerArm, HumanBone::kLeftHand, o.lowerArmRadius});
    limbs.push_back({HumanBone::kRightUpperArm, HumanBone::kRightLowerArm, o.upperArmRadius});
    limbs.push_back({HumanBone::kRightLowerArm, HumanBone::kRightHand, o.lowerArmRadius});
  }
  for (const Limb& limb : limbs) {
    const glm::vec3 a = TPosePosition(limb.start), b = TPosePosition(limb.end);
    const glm::vec3 axis = glm::normalize(b - a);
    const glm::vec3 u = std::fabs(axis.y) < 0.9f ? glm::normalize(glm::cross(axis, {0, 1, 0}))
                                                 : glm::normalize(glm::cross(axis, {1, 0, 0}));
    const glm::vec3 v = glm::cross(axis, u);
    const float length = glm::length(b - a) + 0.04f;
    const int joint = Index(limb.start);
    builder.Tube(
        11, 16,
        [&](int r, int s) {
          const float angle = twoPi * static_cast<float>(s) / 16.0f;
          return a - 0.02f * axis + axis * (length * static_cast<float>(r) / 10.0f) +
                 limb.radius * (std::cos(angle) * u + std::sin(angle) * v);
        },
        [&](int) { return joint; }, true, true);
  }
  // Trunk: elliptic cylinder from y 0.85 to 1.47, 32 sides.
  const int trunkRings = 32;
  builder.Tube(
      trunkRings, 32,
      [&](int r, int s) {
        const float y = 0.85f + 0.62f * static_cast<float>(r) / static_cast<float>(trunkRings - 1);
        const float angle = twoPi * static_cast<float>(s) / 32.0f;
        return glm::vec3(0.16f * std::sin(angle), y, o.bellyHalfDepth * std::cos(angle));
      },
      [&](int r) {
        const float y = 0.85f + 0.62f * static_cast<float>(r) / static_cast<float>(trunkRings - 1);
        return Index(y < 1.0f    ? HumanBone::kHips
                     : y < 1.15f ? HumanBone::kSpine
                     : y < 1.3f  ? HumanBone::kChest
                                 : HumanBone::kUpperChest);
      },
      true, true);
  // Neck: radius 0.06 from y 1.44 to 1.62.
  builder.Tube(
      8, 16,
      [&](int r, int s) {
        const float angle = twoPi * static_cast<float>(s) / 16.0f;
        return glm::vec3(0.06f * std::sin(angle), 1.44f + 0.18f * static_cast<float>(r) / 7.0f,
                         0.06f * std::cos(angle));
      },
      [&](int) { return Index(HumanBone::kNeck); }, true, true);
  // Head: ellipsoid centre (0, 1.66, 0.01), semi-axes (0.078, 0.095, 0.097): chin at 1.565,
  // top at 1.755.
  builder.Tube(
      25, 24,
      [&](int r, int s) {
        const float polar = glm::pi<float>() * (static_cast<float>(r) + 0.5f) / 25.0f;
        const float angle = twoPi * static_cast<float>(s) / 24.0f;
        return glm::vec3(0.078f * std::sin(polar) * std::sin(angle),
                         1.66f - 0.095f * std::cos(polar),
                         0.01f + 0.097f * std::sin(polar) * std::cos(angle));
      },
      [&](int) { return Index(HumanBone::kHead); }, true, true);
  asset.meshes.push_back(mesh);
  return asset;
}

}  // namespace egomap::test
