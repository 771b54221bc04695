// Hand-built humanoid poses and posed body surfaces for the egocentric coordinate tests and
// benchmark (no dependence on the BSA calibration code, so every number is known by hand).
//
// Metres, +Y up, +Z the body's forward, the character's left at +X. Canonical frames as in
// character.h: +Y along the bone toward its canonical child (hands, feet and head take their
// parent segment's direction), +Z toward the front.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "engine/egocentric_coordinates.h"
#include "egomap/humanoid.h"
#include "egomap/math.h"

namespace egomap::test {

inline void SetPosition(HumanoidPose* pose, HumanBone bone, const glm::vec3& p) {
  pose->positionWorld[Index(bone)] = p;
}
inline glm::vec3 PositionOf(const HumanoidPose& pose, HumanBone bone) {
  return pose.positionWorld[Index(bone)];
}

// Canonical child used for the bone's direction (kCount: take the parent's direction).
inline HumanBone TestCanonicalChild(HumanBone bone) {
  using H = HumanBone;
  switch (bone) {
    case H::kHips:
      return H::kSpine;
    case H::kSpine:
      return H::kChest;
    case H::kChest:
      return H::kNeck;
    case H::kUpperChest:
      return H::kNeck;
    case H::kNeck:
      return H::kHead;
    case H::kLeftShoulder:
      return H::kLeftUpperArm;
    case H::kLeftUpperArm:
      return H::kLeftLowerArm;
    case H::kLeftLowerArm:
      return H::kLeftHand;
    case H::kRightShoulder:
      return H::kRightUpperArm;
    case H::kRightUpperArm:
      return H::kRightLowerArm;
    case H::kRightLowerArm:
      return H::kRightHand;
    case H::kLeftUpperLeg:
      return H::kLeftLowerLeg;
    case H::kLeftLowerLeg:
      return H::kLeftFoot;
    case H::kRightUpperLeg:
      return H::kRightLowerLeg;
    case H::kRightLowerLeg:
      return H::kRightFoot;
    default:
      return H::kCount;
  }
}

// Sets every canonical rotation from the positions: +Y toward the canonical child, +Z toward
// `forward`. Parents before children (enum order), so hands/feet/head copy their parent's frame.
inline void SetFramesFromPositions(HumanoidPose* pose, const glm::vec3& forward = {0, 0, 1}) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone bone = static_cast<HumanBone>(b);
    const HumanBone child = TestCanonicalChild(bone);
    glm::vec3 dir(0.0f);
    if (child != HumanBone::kCount) dir = PositionOf(*pose, child) - PositionOf(*pose, bone);
    if (glm::dot(dir, dir) > 1e-12f) {
      pose->rotationWorld[b] = FrameFromAxes(dir, forward);
    } else {
      const HumanBone parent = RequiredParent(bone);
      pose->rotationWorld[b] =
          parent == HumanBone::kCount ? glm::quat(1, 0, 0, 0) : pose->rotationWorld[Index(parent)];
    }
  }
}

// A T-pose: hips 1.0 m, arms along +-X at shoulder height 1.45 m.
inline HumanoidPose MakeTPose() {
  using H = HumanBone;
  HumanoidPose pose;
  for (auto& q : pose.rotationWorld) q = glm::quat(1, 0, 0, 0);
  SetPosition(&pose, H::kHips, {0, 1.0f, 0});
  SetPosition(&pose, H::kSpine, {0, 1.1f, 0});
  SetPosition(&pose, H::kChest, {0, 1.3f, 0});
  SetPosition(&pose, H::kUpperChest, {0, 1.3f, 0});  // optional: parent's values
  SetPosition(&pose, H::kNeck, {0, 1.5f, 0});
  SetPosition(&pose, H::kHead, {0, 1.6f, 0});
  for (int side = 0; side < 2; ++side) {
    const float s = side == 0 ? 1.0f : -1.0f;  // left = +X
    const bool left = side == 0;
    SetPosition(&pose, left ? H::kLeftShoulder : H::kRightShoulder, {0, 1.3f, 0});
    SetPosition(&pose, left ? H::kLeftUpperArm : H::kRightUpperArm, {0.2f * s, 1.45f, 0});
    SetPosition(&pose, left ? H::kLeftLowerArm : H::kRightLowerArm, {0.5f * s, 1.45f, 0});
    SetPosition(&pose, left ? H::kLeftHand : H::kRightHand, {0.75f * s, 1.45f, 0});
    SetPosition(&pose, left ? H::kLeftUpperLeg : H::kRightUpperLeg, {0.1f * s, 0.95f, 0});
    SetPosition(&pose, left ? H::kLeftLowerLeg : H::kRightLowerLeg, {0.1f * s, 0.5f, 0});
    SetPosition(&pose, left ? H::kLeftFoot : H::kRightFoot, {0.1f * s, 0.08f, 0});
    SetPosition(&pose, left ? H::kLeftToes : H::kRightToes, {0.1f * s, 0.08f, 0});
  }
  SetFramesFromPositions(&pose);
  return pose;
}

// The T-pose with the left hand 10 cm in front of the belly triangle (at (0.02, 1.1, 0.22)), the
// left elbow at (0.25, 1.2, 0.1), and a hand rotation that is not its forearm's frame.
inline HumanoidPose MakeReachingPose() {
  HumanoidPose pose = MakeTPose();
  SetPosition(&pose, HumanBone::kLeftLowerArm, {0.25f, 1.2f, 0.1f});
  SetPosition(&pose, HumanBone::kLeftHand, {0.02f, 1.1f, 0.22f});
  // Knees bent forward and a raised right forearm, so legs and arms cross nothing in a plane.
  SetPosition(&pose, HumanBone::kRightLowerArm, {-0.45f, 1.35f, 0.15f});
  SetPosition(&pose, HumanBone::kRightHand, {-0.35f, 1.55f, 0.3f});
  SetPosition(&pose, HumanBone::kLeftLowerLeg, {0.12f, 0.55f, 0.12f});
  SetPosition(&pose, HumanBone::kRightLowerLeg, {-0.12f, 0.56f, 0.1f});
  SetFramesFromPositions(&pose);
  pose.rotationWorld[Index(HumanBone::kLeftHand)] =
      glm::normalize(glm::angleAxis(0.7f, glm::normalize(glm::vec3(0.3f, -1.0f, 0.5f))) *
                     pose.rotationWorld[Index(HumanBone::kLeftHand)]);
  return pose;
}

// Test triangles: left/right symmetric (vertex a is the mirror of b, ab along the anchor's +X),
// offsets in the anchor bone's canonical frame. All other triangles are degenerate (skipped).
struct TestTriangle {
  HumanBone anchor;
  glm::vec3 a, b, c;
};
constexpr int kTestTriangleCount = 4;
enum TestTriangleName { kBelly = 0, kChestFront, kFace, kBack };
inline const std::array<TestTriangle, kTestTriangleCount>& TestTriangles() {
  static const std::array<TestTriangle, kTestTriangleCount> triangles = {{
      {HumanBone::kSpine, {-0.12f, -0.05f, 0.12f}, {0.12f, -0.05f, 0.12f}, {0, 0.12f, 0.12f}},
      {HumanBone::kChest, {-0.14f, 0.0f, 0.13f}, {0.14f, 0.0f, 0.13f}, {0, 0.15f, 0.13f}},
      {HumanBone::kHead, {-0.07f, -0.05f, 0.1f}, {0.07f, -0.05f, 0.1f}, {0, 0.08f, 0.1f}},
      {HumanBone::kChest, {0.12f, 0.0f, -0.1f}, {-0.12f, 0.0f, -0.1f}, {0, 0.15f, -0.1f}},
  }};
  return triangles;
}
// The element id of each test triangle: the first trunk triangle whose topology anchor is the
// test triangle's anchor (so the kinematic path starts where the triangle rides), else 10 + i.
inline int TestTriangleElement(int i) {
  const TrunkTopology& topology = GetTrunkTopology();
  int taken[kTestTriangleCount] = {-1, -1, -1, -1};
  for (int k = 0; k <= i; ++k) {
    int found = -1;
    for (int e = 0; e < kTrunkTriangleCount && found < 0; ++e) {
      bool used = false;
      for (int m = 0; m < k; ++m) used = used || taken[m] == e;
      if (!used && topology.triangleAnchor[e] == TestTriangles()[k].anchor) found = e;
    }
    if (found < 0) found = 10 + k;
    taken[k] = found;
  }
  return taken[i];
}

inline SurfaceTriangle MakeSurfaceTriangle(const glm::vec3& a, const glm::vec3& b,
                                           const glm::vec3& c) {
  SurfaceTriangle t;
  t.aWorld = a;
  t.bWorld = b;
  t.cWorld = c;
  const glm::vec3 cross = glm::cross(b - a, c - a);
  const float twiceArea = glm::length(cross);
  t.area = 0.5f * twiceArea;
  if (twiceArea > 0.0f && glm::length(b - a) > 0.0f) {
    t.normalWorld = cross / twiceArea;
    // As PoseBodySurface: +Y along the median from a, +Z the normal.
    t.frameWorld = FrameFromAxes(0.5f * (b + c) - a, t.normalWorld);
  } else {
    t.normalWorld = glm::vec3(0.0f);
    t.frameWorld = glm::quat(1, 0, 0, 0);
  }
  return t;
}

constexpr std::array<float, kLimbSegmentCount> kTestCapsuleRadius = {0.05f, 0.04f, 0.05f, 0.04f,
                                                                     0.07f, 0.05f, 0.07f, 0.05f};

// Surface posed with `pose`; offsets and radii multiplied by `scale`.
inline PosedSurface MakeTestSurface(const HumanoidPose& pose, float scale = 1.0f) {
  PosedSurface surface;
  const glm::vec3 hips = PositionOf(pose, HumanBone::kHips);
  for (auto& v : surface.verticesWorld) v = hips;
  for (auto& t : surface.triangles) t = MakeSurfaceTriangle(hips, hips, hips);
  for (int i = 0; i < kTestTriangleCount; ++i) {
    const TestTriangle& tt = TestTriangles()[i];
    const glm::vec3 origin = PositionOf(pose, tt.anchor);
    const glm::quat frame = pose.rotationWorld[Index(tt.anchor)];
    surface.triangles[TestTriangleElement(i)] =
        MakeSurfaceTriangle(origin + frame * (scale * tt.a), origin + frame * (scale * tt.b),
                            origin + frame * (scale * tt.c));
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    SurfaceCapsule& cap = surface.capsules[s];
    const HumanBone start = SegmentStartBone(static_cast<LimbSegment>(s));
    cap.startWorld = PositionOf(pose, start);
    cap.endWorld = PositionOf(pose, SegmentEndBone(static_cast<LimbSegment>(s)));
    cap.radius = scale * kTestCapsuleRadius[s];
    cap.frameWorld = pose.rotationWorld[Index(start)];
    cap.length = glm::length(cap.endWorld - cap.startWorld);
  }
  return surface;
}

// Pose with every position and rotation mapped by x -> rotation * (scale * x) + translation.
inline HumanoidPose TransformPose(const HumanoidPose& pose, const glm::quat& rotation, float scale,
                                  const glm::vec3& translation) {
  HumanoidPose out = pose;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    out.positionWorld[b] = rotation * (scale * pose.positionWorld[b]) + translation;
    out.rotationWorld[b] = glm::normalize(rotation * pose.rotationWorld[b]);
  }
  return out;
}

// Left-right mirror (x -> -x): left and right bones swap; a rotation R becomes M R M with
// M = diag(-1, 1, 1), i.e. (w, x, y, z) -> (w, x, -y, -z), which keeps canonical frames canonical.
inline glm::vec3 MirrorX(const glm::vec3& p) { return {-p.x, p.y, p.z}; }
inline glm::quat MirrorX(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }
inline HumanBone MirrorBone(HumanBone bone) {
  using H = HumanBone;
  const int b = Index(bone);
  if (b >= Index(H::kLeftShoulder) && b <= Index(H::kLeftHand))
    return static_cast<H>(b + Index(H::kRightShoulder) - Index(H::kLeftShoulder));
  if (b >= Index(H::kRightShoulder) && b <= Index(H::kRightHand))
    return static_cast<H>(b - Index(H::kRightShoulder) + Index(H::kLeftShoulder));
  if (b >= Index(H::kLeftUpperLeg) && b <= Index(H::kLeftToes))
    return static_cast<H>(b + Index(H::kRightUpperLeg) - Index(H::kLeftUpperLeg));
  if (b >= Index(H::kRightUpperLeg) && b <= Index(H::kRightToes))
    return static_cast<H>(b - Index(H::kRightUpperLeg) + Index(H::kLeftUpperLeg));
  return bone;
}
inline HumanoidPose MirrorPose(const HumanoidPose& pose) {
  HumanoidPose out;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int m = Index(MirrorBone(static_cast<HumanBone>(b)));
    out.positionWorld[m] = MirrorX(pose.positionWorld[b]);
    out.rotationWorld[m] = MirrorX(pose.rotationWorld[b]);
  }
  return out;
}
// Element of the mirrored surface that corresponds to element e (test triangles are symmetric).
inline int MirrorElement(int element) {
  if (element < kTrunkTriangleCount) return element;
  return CapsuleElementId(static_cast<LimbSegment>((element - kTrunkTriangleCount) ^ 2));
}

}  // namespace egomap::test
