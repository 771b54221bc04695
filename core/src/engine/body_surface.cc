// Body surface approximation (METHOD.md section 2): limb segment naming, the fixed trunk/head
// mesh topology, posing, and the calibration JSON.
#include "egomap/body_surface.h"

#include <array>
#include <cmath>
#include <glm/gtc/constants.hpp>

#include "engine/body_surface_internal.h"

namespace egomap {
namespace internal {
namespace {

using B = HumanBone;
using L = TrunkLevel;

// One line per vertex: name, anchor bone, level, azimuth, elevation, mirror. Ids are part of the
// contract (same on every character): append only.
constexpr TrunkVertexSpec kSpecs[kTrunkVertexCount] = {
    // Hips ring (4), on hips, just above the hip joints.
    {"hipFront", B::kHips, L::kHips, 0, 0, 0},
    {"leftHip", B::kHips, L::kHips, 90, 0, 3},
    {"hipBack", B::kHips, L::kHips, 180, 0, 2},
    {"rightHip", B::kHips, L::kHips, -90, 0, 1},
    // Belly ring (6), on spine, at the navel.
    {"navel", B::kSpine, L::kBelly, 0, 0, 4},
    {"leftBellyFront", B::kSpine, L::kBelly, 65, 0, 9},
    {"leftBellyBack", B::kSpine, L::kBelly, 115, 0, 8},
    {"lowerBack", B::kSpine, L::kBelly, 180, 0, 7},
    {"rightBellyBack", B::kSpine, L::kBelly, -115, 0, 6},
    {"rightBellyFront", B::kSpine, L::kBelly, -65, 0, 5},
    // Chest ring (6), on chest.
    {"sternum", B::kChest, L::kChest, 0, 0, 10},
    {"leftChestFront", B::kChest, L::kChest, 65, 0, 15},
    {"leftChestBack", B::kChest, L::kChest, 115, 0, 14},
    {"upperBack", B::kChest, L::kChest, 180, 0, 13},
    {"rightChestBack", B::kChest, L::kChest, -115, 0, 12},
    {"rightChestFront", B::kChest, L::kChest, -65, 0, 11},
    // Shoulder tops (2), on chest, above the upperArm joints.
    {"leftShoulder", B::kChest, L::kLeftShoulder, 0, 90, 17},
    {"rightShoulder", B::kChest, L::kRightShoulder, 0, 90, 16},
    // Neck ring (4), on neck.
    {"throat", B::kNeck, L::kNeck, 0, 0, 18},
    {"leftNeck", B::kNeck, L::kNeck, 90, 0, 21},
    {"nape", B::kNeck, L::kNeck, 180, 0, 20},
    {"rightNeck", B::kNeck, L::kNeck, -90, 0, 19},
    // Head cage (9), on head, rays from the head centre.
    {"chin", B::kHead, L::kHead, 0, -55, 22},
    {"mouth", B::kHead, L::kHead, 0, -40, 23},
    {"forehead", B::kHead, L::kHead, 0, 35, 24},
    {"headTop", B::kHead, L::kHead, 0, 90, 25},
    {"backHead", B::kHead, L::kHead, 180, 0, 26},
    {"leftCheek", B::kHead, L::kHead, 45, -20, 28},
    {"rightCheek", B::kHead, L::kHead, -45, -20, 27},
    {"leftEar", B::kHead, L::kHead, 90, 0, 30},
    {"rightEar", B::kHead, L::kHead, -90, 0, 29},
};

enum V : uint8_t {
  hipFront,
  leftHip,
  hipBack,
  rightHip,
  navel,
  leftBellyFront,
  leftBellyBack,
  lowerBack,
  rightBellyBack,
  rightBellyFront,
  sternum,
  leftChestFront,
  leftChestBack,
  upperBack,
  rightChestBack,
  rightChestFront,
  leftShoulder,
  rightShoulder,
  throat,
  leftNeck,
  nape,
  rightNeck,
  chin,
  mouth,
  forehead,
  headTop,
  backHead,
  leftCheek,
  rightCheek,
  leftEar,
  rightEar,
};

// The left half and the midline-crossing triangles, counter-clockwise seen from outside. Triangle
// 2i is kLeftHalf[i], triangle 2i + 1 its mirror image.
constexpr uint8_t kLeftHalf[kTrunkTriangleCount / 2][3] = {
    // Bottom cap of the hips ring (normal down).
    {hipFront, hipBack, leftHip},
    // Hips ring -> belly ring.
    {hipFront, leftHip, leftBellyFront},
    {hipFront, leftBellyFront, navel},
    {leftHip, leftBellyBack, leftBellyFront},
    {leftHip, hipBack, leftBellyBack},
    {hipBack, lowerBack, leftBellyBack},
    // Belly ring -> chest ring.
    {navel, leftBellyFront, leftChestFront},
    {navel, leftChestFront, sternum},
    {leftBellyFront, leftBellyBack, leftChestBack},
    {leftBellyFront, leftChestBack, leftChestFront},
    {leftBellyBack, lowerBack, upperBack},
    {leftBellyBack, upperBack, leftChestBack},
    // Chest ring -> shoulder top -> neck ring.
    {sternum, leftChestFront, throat},
    {leftChestFront, leftNeck, throat},
    {leftChestFront, leftShoulder, leftNeck},
    {leftChestFront, leftChestBack, leftShoulder},
    {leftChestBack, leftNeck, leftShoulder},
    {leftChestBack, nape, leftNeck},
    {upperBack, nape, leftChestBack},
    // Neck ring -> lower head (chin, ears, back of the head).
    {throat, leftNeck, leftEar},
    {throat, leftEar, chin},
    {leftNeck, nape, backHead},
    {leftNeck, backHead, leftEar},
    // Face and skull.
    {chin, leftCheek, mouth},
    {chin, leftEar, leftCheek},
    {mouth, leftCheek, forehead},
    {leftCheek, leftEar, forehead},
    {leftEar, headTop, forehead},
    {leftEar, backHead, headTop},
};

TrunkTopology BuildTopology() {
  TrunkTopology t;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    t.vertexAnchor[v] = kSpecs[v].anchor;
    t.vertexName[v] = kSpecs[v].name;
  }
  for (int i = 0; i < kTrunkTriangleCount / 2; ++i) {
    const uint8_t a = kLeftHalf[i][0], b = kLeftHalf[i][1], c = kLeftHalf[i][2];
    t.triangles[2 * i] = {a, b, c};
    t.triangles[2 * i + 1] = {static_cast<uint8_t>(kSpecs[a].mirror),
                              static_cast<uint8_t>(kSpecs[c].mirror),
                              static_cast<uint8_t>(kSpecs[b].mirror)};
  }
  // Anchor of a triangle: the bone most of its vertices ride on; if all three differ, the one
  // nearest the hips (HumanBone order follows the spine upward).
  for (int i = 0; i < kTrunkTriangleCount; ++i) {
    const HumanBone a = t.vertexAnchor[t.triangles[i][0]];
    const HumanBone b = t.vertexAnchor[t.triangles[i][1]];
    const HumanBone c = t.vertexAnchor[t.triangles[i][2]];
    HumanBone anchor;
    if (a == b || a == c) {
      anchor = a;
    } else if (b == c) {
      anchor = b;
    } else {
      anchor = Index(a) < Index(b) ? a : b;
      anchor = Index(anchor) < Index(c) ? anchor : c;
    }
    t.triangleAnchor[i] = anchor;
  }
  return t;
}

}  // namespace

const TrunkVertexSpec& GetTrunkVertexSpec(int vertex) {
  if (vertex < 0 || vertex >= kTrunkVertexCount) return kSpecs[0];
  return kSpecs[vertex];
}

glm::vec3 SpecDirectionBody(const TrunkVertexSpec& spec) {
  const float az = glm::radians(spec.azimuthDegrees);
  const float el = glm::radians(spec.elevationDegrees);
  const float horizontal = std::cos(el);
  // x = left, y = up, z = forward.
  glm::vec3 d(horizontal * std::sin(az), std::sin(el), horizontal * std::cos(az));
  return glm::normalize(d);
}

}  // namespace internal

// ---------------------------------------------------------------------------------------------
// Limb segments.

const char* LimbSegmentName(LimbSegment s) {
  switch (s) {
    case LimbSegment::kLeftUpperArm:
      return "leftUpperArm";
    case LimbSegment::kLeftLowerArm:
      return "leftLowerArm";
    case LimbSegment::kRightUpperArm:
      return "rightUpperArm";
    case LimbSegment::kRightLowerArm:
      return "rightLowerArm";
    case LimbSegment::kLeftUpperLeg:
      return "leftUpperLeg";
    case LimbSegment::kLeftLowerLeg:
      return "leftLowerLeg";
    case LimbSegment::kRightUpperLeg:
      return "rightUpperLeg";
    case LimbSegment::kRightLowerLeg:
      return "rightLowerLeg";
    case LimbSegment::kCount:
      break;
  }
  return "unknown";
}

Limb LimbOf(LimbSegment s) {
  const int i = Index(s);
  if (i < 0 || i >= kLimbSegmentCount) return Limb::kCount;
  return static_cast<Limb>(i / 2);
}

LimbSegment UpperSegment(Limb l) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return LimbSegment::kCount;
  return static_cast<LimbSegment>(2 * i);
}

LimbSegment LowerSegment(Limb l) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return LimbSegment::kCount;
  return static_cast<LimbSegment>(2 * i + 1);
}

namespace {
// Root, mid, end bone of each limb.
constexpr HumanBone kLimbBones[kLimbCount][3] = {
    {HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm, HumanBone::kLeftHand},
    {HumanBone::kRightUpperArm, HumanBone::kRightLowerArm, HumanBone::kRightHand},
    {HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot},
    {HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, HumanBone::kRightFoot},
};
HumanBone LimbBone(Limb l, int k) {
  const int i = Index(l);
  if (i < 0 || i >= kLimbCount) return HumanBone::kCount;
  return kLimbBones[i][k];
}
}  // namespace

HumanBone LimbRootBone(Limb l) { return LimbBone(l, 0); }
HumanBone LimbMidBone(Limb l) { return LimbBone(l, 1); }
HumanBone LimbEndBone(Limb l) { return LimbBone(l, 2); }

HumanBone SegmentStartBone(LimbSegment s) {
  const Limb l = LimbOf(s);
  if (l == Limb::kCount) return HumanBone::kCount;
  return LimbBone(l, Index(s) % 2);
}

HumanBone SegmentEndBone(LimbSegment s) {
  const Limb l = LimbOf(s);
  if (l == Limb::kCount) return HumanBone::kCount;
  return LimbBone(l, Index(s) % 2 + 1);
}

LimbSegment MirroredSegment(LimbSegment s) {
  const int i = Index(s);
  if (i < 0 || i >= kLimbSegmentCount) return LimbSegment::kCount;
  // Limbs come in left/right pairs: arms 0,1 and legs 2,3, two segments each.
  return static_cast<LimbSegment>(i ^ 2);
}

// ---------------------------------------------------------------------------------------------
// Topology.

const TrunkTopology& GetTrunkTopology() {
  static const TrunkTopology topology = internal::BuildTopology();
  return topology;
}

int MirroredTrunkVertex(int v) {
  if (v < 0 || v >= kTrunkVertexCount) return -1;
  return internal::GetTrunkVertexSpec(v).mirror;
}

int MirroredTrunkTriangle(int t) {
  if (t < 0 || t >= kTrunkTriangleCount) return -1;
  return t ^ 1;
}

int FindTrunkVertex(const std::string& name) {
  for (int v = 0; v < kTrunkVertexCount; ++v)
    if (name == internal::GetTrunkVertexSpec(v).name) return v;
  return -1;
}

// ---------------------------------------------------------------------------------------------
// Posing (METHOD.md section 2): vertices ride on their anchor's canonical frame.

void PoseBodySurface(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                     PosedSurface* out) {
  if (out == nullptr) return;
  const TrunkTopology& topology = GetTrunkTopology();
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const int anchor = Index(topology.vertexAnchor[v]);
    out->verticesWorld[v] = pose.positionWorld[anchor] +
                            pose.rotationWorld[anchor] * calibration.vertexOffsetCanonical[v];
  }
  // R_e of every triangle at once (FramesFromAxes, bit for bit FrameFromAxes): +Y along
  // the median from a to mid(b, c), +Z the normal, mirror-covariant (docs/egocentric-coordinates.md
  // "Element frames"). Zero-area triangles get the identity below.
  std::array<glm::vec3, kTrunkTriangleCount> median, normal;
  std::array<bool, kTrunkTriangleCount> zeroArea;
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    // The vertices read float by float and the triangle stored last, so no vec3 goes through the
    // stack in pieces that miss store forwarding (docs/egocentric-coordinates.md "Cost").
    const auto vertex = [&](int k) {
      const glm::vec3& v = out->verticesWorld[topology.triangles[t][k]];
      return glm::vec3(v.x, v.y, v.z);
    };
    const glm::vec3 a = vertex(0);
    const glm::vec3 b = vertex(1);
    const glm::vec3 c = vertex(2);
    const glm::vec3 cross = glm::cross(b - a, c - a);
    const float crossLength = glm::length(cross);
    // Zero area (a zero edge gives a zero cross product): normal zero, area 0, identity frame;
    // users skip it.
    zeroArea[t] = !(crossLength > 1e-12f) || !std::isfinite(crossLength);
    glm::vec3 triangleNormal(0.0f);
    float area = 0.0f;
    if (zeroArea[t]) {
      median[t] = glm::vec3(0.0f, 1.0f, 0.0f);  // any axes: the frame is replaced
      normal[t] = glm::vec3(0.0f, 0.0f, 1.0f);
    } else {
      triangleNormal = cross / crossLength;
      area = 0.5f * crossLength;
      median[t] = 0.5f * (b + c) - a;
      normal[t] = triangleNormal;
    }
    SurfaceTriangle& tri = out->triangles[t];
    tri.aWorld = a;
    tri.bWorld = b;
    tri.cWorld = c;
    tri.normalWorld = triangleNormal;
    tri.area = area;
  }
  std::array<glm::quat, kTrunkTriangleCount> frames;
  FramesFromAxes(median.data(), normal.data(), kTrunkTriangleCount, frames.data());
  for (int t = 0; t < kTrunkTriangleCount; ++t)
    out->triangles[t].frameWorld = zeroArea[t] ? glm::quat(1, 0, 0, 0) : frames[t];
  PoseSurfaceCapsules(calibration, pose, out);
}

void PoseSurfaceCapsules(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                         PosedSurface* out) {
  if (out == nullptr) return;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const LimbSegment segment = static_cast<LimbSegment>(s);
    const int start = Index(SegmentStartBone(segment));
    const int end = Index(SegmentEndBone(segment));
    SurfaceCapsule& capsule = out->capsules[s];
    capsule.startWorld = pose.positionWorld[start];
    capsule.endWorld = pose.positionWorld[end];
    capsule.radius = calibration.capsuleRadius[s];
    capsule.frameWorld = pose.rotationWorld[start];
    capsule.length = glm::length(capsule.endWorld - capsule.startWorld);
  }
}

}  // namespace egomap
