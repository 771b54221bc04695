// Egocentric coordinates on the source (METHOD.md section 3, Appendices A and D).
#include "engine/egocentric_coordinates.h"

#include <cassert>
#include <cmath>
#include <string>

#include "engine/egocentric_planes.h"
#include "engine/geometry.h"
#include "engine/triangle_lanes.h"

namespace egomap {

namespace {

constexpr HumanBone kJointBones[kEgocentricJointCount] = {
    HumanBone::kLeftLowerArm,  HumanBone::kLeftHand,     HumanBone::kRightLowerArm,
    HumanBone::kRightHand,     HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot,
    HumanBone::kRightLowerLeg, HumanBone::kRightFoot};

void AppendError(std::string* errors, const std::string& message) {
  if (!errors->empty()) *errors += "; ";
  *errors += message;
}

bool IsRotation(const glm::quat& q) { return IsFinite(q) && glm::dot(q, q) > 1e-12f; }

}  // namespace

HumanBone EgocentricJointBone(int joint) {
  return joint >= 0 && joint < kEgocentricJointCount ? kJointBones[joint] : HumanBone::kCount;
}
Limb EgocentricJointLimb(int joint) {
  return joint >= 0 && joint < kEgocentricJointCount ? static_cast<Limb>(joint / 2) : Limb::kCount;
}
bool IsEndJoint(int joint) { return joint >= 0 && joint < kEgocentricJointCount && joint % 2 == 1; }
int MirrorEgocentricJoint(int joint) {
  // Left <-> right within the arms (0..3) and within the legs (4..7).
  return joint >= 0 && joint < kEgocentricJointCount ? joint ^ 2 : -1;
}

KinematicPath BuildKinematicPath(HumanBone anchor, HumanBone jointBone, bool capsuleAxis) {
  KinematicPath path;
  // Optional bones are not on every character: start from the nearest required ancestor.
  for (int guard = 0; guard < kHumanBoneCount && anchor != HumanBone::kCount && !IsRequired(anchor);
       ++guard) {
    anchor = RequiredParent(anchor);
  }
  if (anchor == HumanBone::kCount || jointBone == HumanBone::kCount) return path;
  // Chains to the root (hips), at most kHumanBoneCount long: no recursion.
  std::array<HumanBone, kHumanBoneCount> up{}, down{};
  int upCount = 0, downCount = 0;
  for (HumanBone b = anchor; b != HumanBone::kCount && upCount < kHumanBoneCount;
       b = RequiredParent(b)) {
    up[upCount++] = b;
  }
  for (HumanBone b = jointBone; b != HumanBone::kCount && downCount < kHumanBoneCount;
       b = RequiredParent(b)) {
    down[downCount++] = b;
  }
  // Lowest common ancestor: the first bone of the anchor's chain on the joint's chain.
  int lcaUp = -1, lcaDown = -1;
  for (int i = 0; i < upCount && lcaUp < 0; ++i) {
    for (int k = 0; k < downCount; ++k) {
      if (up[i] == down[k]) {
        lcaUp = i;
        lcaDown = k;
        break;
      }
    }
  }
  if (lcaUp < 0) return path;
  const int boneCount = lcaUp + 1 + lcaDown;
  const int length = boneCount - 1 + (capsuleAxis ? 1 : 0);
  if (boneCount > kMaxKinematicPath + 1 || length > kMaxKinematicPath) return path;
  for (int i = 0; i <= lcaUp; ++i) {
    if (i > 0) path.segmentChild[path.boneCount - 1] = up[i - 1];
    path.bones[path.boneCount++] = up[i];
  }
  for (int k = lcaDown - 1; k >= 0; --k) {
    path.segmentChild[path.boneCount - 1] = down[k];
    path.bones[path.boneCount++] = down[k];
  }
  path.length = length;
  path.startsOnCapsuleAxis = capsuleAxis;
  return path;
}

bool IsElementOfJoint(int joint, int element) {
  if (joint < 0 || joint >= kEgocentricJointCount || element < 0 ||
      element >= kSurfaceElementCount) {
    return false;
  }
  if (element < kTrunkTriangleCount) return true;
  const LimbSegment segment = static_cast<LimbSegment>(element - kTrunkTriangleCount);
  return LimbOf(segment) != EgocentricJointLimb(joint);
}

const KinematicPath& GetKinematicPath(int joint, int element) {
  // Depends only on the canonical topology: built once (thread-safe static initialisation).
  struct Table {
    std::array<std::array<KinematicPath, kSurfaceElementCount>, kEgocentricJointCount> paths;
    Table() {
      const TrunkTopology& topology = GetTrunkTopology();
      for (int j = 0; j < kEgocentricJointCount; ++j) {
        for (int e = 0; e < kSurfaceElementCount; ++e) {
          if (!IsElementOfJoint(j, e)) continue;
          if (e < kTrunkTriangleCount) {
            paths[j][e] = BuildKinematicPath(topology.triangleAnchor[e], EgocentricJointBone(j),
                                             /*capsuleAxis=*/false);
          } else {
            const LimbSegment s = static_cast<LimbSegment>(e - kTrunkTriangleCount);
            paths[j][e] = BuildKinematicPath(SegmentStartBone(s), EgocentricJointBone(j),
                                             /*capsuleAxis=*/true);
          }
        }
      }
    }
  };
  static const Table table;
  static const KinematicPath empty;
  if (joint < 0 || joint >= kEgocentricJointCount || element < 0 ||
      element >= kSurfaceElementCount) {
    return empty;
  }
  return table.paths[joint][element];
}

int StorageScalarCount(const EgocentricCoordinate& coordinate) {
  // Appendix D: lambda (1) + x-hat (3) + v-hat (3) + beta (4) + C (n) + two ids (2).
  return coordinate.valid ? 1 + 3 + 3 + 4 + coordinate.pathLength + 2 : 0;
}

int StorageScalarCount(const EgocentricCoordinates& coordinates) {
  int total = 0;
  for (const auto& joint : coordinates.entries)
    for (const EgocentricCoordinate& c : joint) total += StorageScalarCount(c);
  return total;
}

float NormalizedImportance(const EgocentricCoordinates& coordinates, int joint, int element) {
  if (joint < 0 || joint >= kEgocentricJointCount || element < 0 ||
      element >= kSurfaceElementCount) {
    return 0.0f;
  }
  const EgocentricCoordinate& c = coordinates.entries[joint][element];
  const float sum = coordinates.importanceSum[joint];
  return c.valid && sum > 0.0f ? c.importance / sum : 0.0f;
}

float ProximityImportance(float displacementLength, float epsilon) {
  return displacementLength <= epsilon ? 1.0f / epsilon : 1.0f / displacementLength;
}

float OrthogonalityImportance(float cosAlpha, float epsilon) {
  // (choice, METHOD.md 3.3) floor epsilon instead of the printed cos(epsilon) ~ 1.
  return cosAlpha <= epsilon ? epsilon : cosAlpha;
}

bool IsDegenerateTriangle(const SurfaceTriangle& triangle) {
  const glm::vec3 cross =
      glm::cross(triangle.bWorld - triangle.aWorld, triangle.cWorld - triangle.aWorld);
  const float twiceArea = glm::length(cross);
  // Relative to the squared edge lengths so the test is scale-free; also trust a zero normal.
  const float edges =
      glm::dot(triangle.bWorld - triangle.aWorld, triangle.bWorld - triangle.aWorld) +
      glm::dot(triangle.cWorld - triangle.aWorld, triangle.cWorld - triangle.aWorld);
  const float normal2 = glm::dot(triangle.normalWorld, triangle.normalWorld);
  return !(twiceArea > 1e-6f * edges) || !(twiceArea > 1e-12f) || !(normal2 > 0.25f);
}

TriangleTests ComputeTriangleTests(const PosedSurface& surface) {
  TriangleTests tests;
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    const SurfaceTriangle& tri = surface.triangles[t];
    tests.degenerate[t] = IsDegenerateTriangle(tri);
    tests.zeroArea[t] =
        !tests.degenerate[t] && IsZeroAreaTriangle(tri.aWorld, tri.bWorld, tri.cWorld);
  }
  return tests;
}

glm::quat ElementFrameWorld(const PosedSurface& surface, int element) {
  if (element >= 0 && element < kTrunkTriangleCount) {
    // Posed once per pose by PoseBodySurface: +Y along the median from a, +Z the normal. The
    // mirror image of triangle (a, b, c) is (m(a), m(c), m(b)), whose median from m(a) is the
    // mirrored median, so mirrored poses get mirrored frames exactly (an edge-based x axis would
    // not; docs/egocentric-coordinates.md).
    return surface.triangles[element].frameWorld;
  }
  if (element >= kTrunkTriangleCount && element < kSurfaceElementCount)
    return SegmentFrameWorld(surface.capsules[element - kTrunkTriangleCount]);
  return glm::quat(1, 0, 0, 0);
}

namespace egocentric_internal {

void ValidatePose(const HumanoidPose& pose, const char* name, std::string* errors) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const char* bone = HumanBoneName(static_cast<HumanBone>(b));
    if (!IsFinite(pose.positionWorld[b]))
      AppendError(errors, std::string(name) + ".positionWorld[" + bone + "] is not finite");
    if (!IsRotation(pose.rotationWorld[b]))
      AppendError(errors, std::string(name) + ".rotationWorld[" + bone +
                              "] is not a finite non-zero quaternion");
  }
}

void ValidateSurface(const PosedSurface& surface, const char* name, std::string* errors) {
  // Messages are only built on failure: Validate runs every frame and must not allocate.
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    const SurfaceTriangle& tri = surface.triangles[t];
    const bool vertices = IsFinite(tri.aWorld) && IsFinite(tri.bWorld) && IsFinite(tri.cWorld);
    const bool normal = IsFinite(tri.normalWorld) && std::isfinite(tri.area);
    const bool frame = IsRotation(tri.frameWorld);
    if (vertices && normal && frame) continue;
    const std::string where = std::string(name) + ".triangles[" + std::to_string(t) + "]";
    if (!vertices) AppendError(errors, where + " has a non-finite vertex");
    if (!normal) AppendError(errors, where + " has a non-finite normal or area");
    if (!frame) AppendError(errors, where + ".frameWorld is not a finite non-zero quaternion");
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const SurfaceCapsule& cap = surface.capsules[s];
    const bool axis = IsFinite(cap.startWorld) && IsFinite(cap.endWorld);
    const bool radius = std::isfinite(cap.radius) && cap.radius >= 0.0f;
    const bool frame = IsRotation(cap.frameWorld);
    if (axis && radius && frame) continue;
    const std::string where =
        std::string(name) + ".capsules[" + LimbSegmentName(static_cast<LimbSegment>(s)) + "]";
    if (!axis) AppendError(errors, where + " has a non-finite axis end");
    if (!radius) AppendError(errors, where + ".radius is negative or not finite");
    if (!frame) AppendError(errors, where + ".frameWorld is not a finite non-zero quaternion");
  }
}

}  // namespace egocentric_internal

Status ComputeEgocentricCoordinates::Validate() const {
  std::string errors;
  if (pose == nullptr) AppendError(&errors, "pose is null");
  if (surface == nullptr) AppendError(&errors, "surface is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (!std::isfinite(epsilon) || !(epsilon > 0.0f))
    AppendError(&errors, "epsilon must be finite and > 0 (got " + std::to_string(epsilon) + ")");
  if (!(importanceCutoff >= 0.0f && importanceCutoff < 0.5f))
    AppendError(&errors, "importanceCutoff must be in [0, 0.5)");
  if (pose != nullptr) egocentric_internal::ValidatePose(*pose, "pose", &errors);
  if (surface != nullptr) egocentric_internal::ValidateSurface(*surface, "surface", &errors);
  if (errors.empty()) return Status::Ok();
  return Status::Error("ComputeEgocentricCoordinates: " + errors);
}

namespace {

using egocentric_internal::kMinPathScale;
using egocentric_internal::kOnSurfaceFraction;
using egocentric_internal::kTinyLength;

// What every joint of one pose shares: the bone segments its kinematic paths walk, and each
// element's frame R_e, normal and triangle tests (degenerate triangles are skipped).
struct PoseElements {
  std::array<glm::vec3, kHumanBoneCount> boneSegment;  // a bone's segment from its RequiredParent
  std::array<float, kHumanBoneCount> boneLength;
  std::array<glm::quat, kSurfaceElementCount> frames;
  std::array<bool, kSurfaceElementCount> degenerate;
  std::array<glm::vec3, kTrunkTriangleCount> triangleNormal;  // n, the same for every joint
  std::array<float, kTrunkTriangleCount> normalX, normalY, normalZ;  // n again, in lanes
  std::array<bool, kTrunkTriangleCount> zeroArea;  // ClosestPointOnTriangle's own test, hoisted
  lanes::TriangleLanes triangles;
};

// 3.2-3.3 of every triangle entry of one joint, one array per value (TriangleImportances).
struct TriangleEntryLanes {
  std::array<float, kTrunkTriangleCount> vx, vy, vz;  // v = p - x
  std::array<float, kTrunkTriangleCount> vLength, cosAlpha, importance;
};

// One joint of the pose: its position, rotation and the closest points on every triangle.
struct JointState {
  int joint = 0;
  glm::vec3 positionWorld{0.0f};
  glm::quat rotationWorld{1.0f, 0, 0, 0};
  const EffectorShape* shape = nullptr;
  lanes::TrianglePointLanes closestLanes;  // the zero-area triangles' points patched in
  TriangleEntryLanes triangleEntries;
  std::array<glm::vec3, kLimbSegmentCount> capsuleAxisPoint;  // c of each capsule entry
};

// Every bone segment of a kinematic path is a bone's segment from its RequiredParent.
void PrepareBoneSegments(const HumanoidPose& pose, PoseElements* elements) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone parent = RequiredParent(static_cast<HumanBone>(b));
    elements->boneSegment[b] = parent == HumanBone::kCount
                                   ? glm::vec3(0.0f)
                                   : pose.positionWorld[b] - pose.positionWorld[Index(parent)];
    elements->boneLength[b] = glm::length(elements->boneSegment[b]);
  }
}

// Element frames R_e, once per pose: the triangles' posed frames, the capsules'
// SegmentFrameWorld (8 at once); identity for a degenerate triangle.
void PrepareElementFrames(const PosedSurface& surface, const TriangleTests* triangleTests,
                          const std::array<glm::quat, kLimbSegmentCount>* segmentFrames,
                          PoseElements* elements) {
  const std::array<glm::quat, kLimbSegmentCount> capsuleFrames =
      segmentFrames != nullptr ? *segmentFrames : SegmentFramesWorld(surface);
  const TriangleTests tests =
      triangleTests != nullptr ? *triangleTests : ComputeTriangleTests(surface);
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    const bool degenerate = e < kTrunkTriangleCount && tests.degenerate[e];
    elements->degenerate[e] = degenerate;
    elements->frames[e] = degenerate                ? glm::quat(1, 0, 0, 0)
                          : e < kTrunkTriangleCount ? surface.triangles[e].frameWorld
                                                    : capsuleFrames[e - kTrunkTriangleCount];
    if (e < kTrunkTriangleCount) {
      // A degenerate triangle's lanes hold a finite placeholder; its entry is never read.
      const glm::vec3 n =
          degenerate ? glm::vec3(0.0f) : glm::normalize(surface.triangles[e].normalWorld);
      elements->triangleNormal[e] = n;
      elements->normalX[e] = n.x;
      elements->normalY[e] = n.y;
      elements->normalZ[e] = n.z;
      elements->zeroArea[e] = !degenerate && tests.zeroArea[e];
    }
  }
  lanes::LoadTriangleLanes(surface, &elements->triangles);
}

// Field by field, not through a default-constructed temporary (docs/egocentric-coordinates.md
// "Cost"). A valid entry sets every field, so only an invalid one is reset.
void ResetEntry(EgocentricCoordinate* c, EgocentricCoordinateDebug* debug) {
  c->importance = 0.0f;
  c->referenceNormalized = glm::vec3(0.0f);
  c->displacementNormalized = glm::vec3(0.0f);
  c->orientationDeviation = glm::quat(1.0f, 0, 0, 0);
  c->pathLength = 0;
  c->valid = false;
  debug->referencePointWorld = glm::vec3(0.0f);
  debug->displacementWorld = glm::vec3(0.0f);
  debug->normalWorld = glm::vec3(0.0f);
  debug->cosAlpha = 0.0f;
  debug->kinematicPathScale = 0.0f;
  debug->limbExtent = 0.0f;
}

// 3.1 The reference point x on element e, its normal n, and x-hat in c->referenceNormalized.
// False for a degenerate triangle.
bool FindReferencePoint(const PosedSurface& surface, const PoseElements& elements,
                        JointState* joint, int e, EgocentricCoordinate* c, glm::vec3* x,
                        glm::vec3* normal) {
  const glm::vec3 p = joint->positionWorld;
  if (e < kTrunkTriangleCount) {
    if (elements.degenerate[e]) return false;
    const lanes::TrianglePointLanes& lanes = joint->closestLanes;
    *x = glm::vec3(lanes.x[e], lanes.y[e], lanes.z[e]);
    c->referenceNormalized = glm::vec3(lanes.u[e], lanes.v[e], lanes.w[e]);
    *normal = elements.triangleNormal[e];
    return true;
  }
  const SurfaceCapsule& cap = surface.capsules[e - kTrunkTriangleCount];
  const glm::quat& frame = elements.frames[e];
  // On the axis (CoincidentCapsuleAxis) the radial direction is the frame's +Z (front).
  const CapsuleProjection projection = ProjectOnCapsule(p, cap);
  joint->capsuleAxisPoint[e - kTrunkTriangleCount] = projection.axisPoint;
  *x = projection.point;
  *normal = projection.normal;
  const glm::vec3 radialLocal = glm::conjugate(frame) * projection.normal;
  const float sinTheta = glm::clamp(radialLocal.y, -1.0f, 1.0f);
  c->referenceNormalized =
      glm::vec3(projection.t, std::atan2(radialLocal.x, radialLocal.z), std::asin(sinTheta));
  return true;
}

// 3.1 x on every triangle: the proper ones at once in lanes, the zero-area ones one by one
// (ClosestPointOnTriangle), patched into the same lanes.
void ClosestPointsOnTriangles(const PosedSurface& surface, const PoseElements& elements,
                              JointState* joint) {
  lanes::TrianglePointLanes& lanes = joint->closestLanes;
  lanes::ClosestPointsOnProperTriangles(joint->positionWorld, elements.triangles, &lanes);
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    if (!elements.zeroArea[e]) continue;
    const SurfaceTriangle& tri = surface.triangles[e];
    const TrianglePoint closest =
        ClosestPointOnTriangle(joint->positionWorld, tri.aWorld, tri.bWorld, tri.cWorld);
    lanes.x[e] = closest.point.x;
    lanes.y[e] = closest.point.y;
    lanes.z[e] = closest.point.z;
    lanes.u[e] = closest.barycentric.x;
    lanes.v[e] = closest.barycentric.y;
    lanes.w[e] = closest.barycentric.z;
  }
}

// 3.2-3.3 of every triangle entry at once, for the joint's limb radius `extent` (0 without one:
// max(0, |v| - 0) is |v| exactly; an effector's extent per entry is applied afterwards): the same IEEE operations in the same order as one
// entry at a time (glm's length and dot sum x, y, then z), every branch computed and selected,
// so the loop runs four triangles to an SSE2 / WASM SIMD instruction and the results are bit for
// bit (docs/egocentric-coordinates.md "Cost", round 7).
void TriangleImportances(const PoseElements& elements, float epsilon, float extent,
                         JointState* joint) {
  const lanes::TrianglePointLanes& x = joint->closestLanes;
  TriangleEntryLanes& out = joint->triangleEntries;
  const float px = joint->positionWorld.x, py = joint->positionWorld.y,
              pz = joint->positionWorld.z;
  const float onSurfaceLength = kOnSurfaceFraction * epsilon;
  const float inverseEpsilon = 1.0f / epsilon;
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    const float vx = px - x.x[e], vy = py - x.y[e], vz = pz - x.z[e];
    const float vLength = std::sqrt(vx * vx + vy * vy + vz * vz);
    const bool onSurface = !(vLength > onSurfaceLength);
    const float dotNormal =
        elements.normalX[e] * vx + elements.normalY[e] * vy + elements.normalZ[e] * vz;
    const float cosAlpha = lanes::Select(onSurface, 1.0f, dotNormal / vLength);
    const float orthogonality = lanes::Select(
        onSurface, 1.0f, lanes::Select(cosAlpha <= epsilon, epsilon, cosAlpha));  // Appendix A (2)
    const float gap = vLength - extent;
    const float proximityLength = lanes::Select(0.0f < gap, gap, 0.0f);  // std::max(0, gap)
    const float proximity = lanes::Select(proximityLength <= epsilon, inverseEpsilon,
                                          1.0f / proximityLength);  // Appendix A (1)
    out.vx[e] = vx;
    out.vy[e] = vy;
    out.vz[e] = vz;
    out.vLength[e] = vLength;
    out.cosAlpha[e] = cosAlpha;
    out.importance[e] = proximity * orthogonality;
  }
}

// 3.1-3.3 for every element of one joint: x, x-hat, v, cos alpha and the importance lambda.
// Returns the joint's importance sum; fills its max and valid count.
float ComputeReferencesAndImportances(const ComputeEgocentricCoordinates& stage,
                                      const PoseElements& elements, JointState* joint,
                                      float* maxImportance, int* validCount) {
  const int j = joint->joint;
  EgocentricCoordinates& out = *stage.output;
  float importanceSum = 0.0f;
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    EgocentricCoordinate& c = out.entries[j][e];
    EgocentricCoordinateDebug& debug = out.debug[j][e];
    c.pathCosine.fill(0.0f);
    c.element = static_cast<int16_t>(e);
    c.joint = static_cast<int16_t>(j);
    const KinematicPath& path = GetKinematicPath(j, e);
    glm::vec3 x, normal;
    // The joint's own limb (or no path), or a degenerate triangle.
    if (path.length == 0 ||
        !FindReferencePoint(*stage.surface, elements, joint, e, &c, &x, &normal)) {
      ResetEntry(&c, &debug);
      continue;
    }

    // 3.2 Displacement and angle to the normal; 3.3 importance (a triangle's from the lanes of
    // TriangleImportances, which has taken the joint's radius as its extent).
    glm::vec3 v;
    float vLength, cosAlpha, orthogonality = 1.0f;
    const bool triangle = e < kTrunkTriangleCount;
    const TriangleEntryLanes& lanes = joint->triangleEntries;
    if (triangle) {
      v = glm::vec3(lanes.vx[e], lanes.vy[e], lanes.vz[e]);
      vLength = lanes.vLength[e];
      cosAlpha = lanes.cosAlpha[e];
    } else {
      v = joint->positionWorld - x;
      vLength = glm::length(v);
      const bool onSurface = !(vLength > kOnSurfaceFraction * stage.epsilon);
      cosAlpha = onSurface ? 1.0f : glm::dot(normal, v) / vLength;
      orthogonality = onSurface ? 1.0f : OrthogonalityImportance(cosAlpha, stage.epsilon);
    }
    float extent = stage.jointRadius != nullptr ? (*stage.jointRadius)[j] : 0.0f;
    const bool effectorExtent = joint->shape != nullptr && vLength > kTinyLength;
    if (effectorExtent)  // toward the element: -v, joint frame
      extent = EffectorExtent(*joint->shape, glm::conjugate(joint->rotationWorld) * (v / -vLength));
    debug.limbExtent = extent;
    if (triangle && !effectorExtent) {
      c.importance = lanes.importance[e];
    } else {
      if (triangle) {
        const bool onSurface = !(vLength > kOnSurfaceFraction * stage.epsilon);
        orthogonality = onSurface ? 1.0f : OrthogonalityImportance(cosAlpha, stage.epsilon);
      }
      const float proximityLength =
          stage.jointRadius != nullptr ? std::max(0.0f, vLength - extent) : vLength;
      c.importance = ProximityImportance(proximityLength, stage.epsilon) * orthogonality;
    }
    c.pathLength = static_cast<uint8_t>(path.length);
    c.valid = true;

    debug.referencePointWorld = x;
    // Float by float: as one vec3 copy GCC moved v through the stack and read it back with an
    // 8-byte load over 4-byte stores, a store-forwarding stall per entry (docs/egocentric-coordinates.md "Cost").
    debug.displacementWorld.x = v.x;
    debug.displacementWorld.y = v.y;
    debug.displacementWorld.z = v.z;
    debug.normalWorld = normal;
    debug.cosAlpha = cosAlpha;

    importanceSum += c.importance;
    if (c.importance > *maxImportance) *maxImportance = c.importance;
    ++*validCount;
  }
  return importanceSum;
}

// 3.5 The kinematic path of entry c: C_k = |cos alpha_k| in c->pathCosine; returns
// tau = sum |s_k| C_k, with the fallbacks for a zero-length path and a v orthogonal to it.
float KinematicPathScale(const PosedSurface& surface, const PoseElements& elements,
                         const JointState& joint, int e, const glm::vec3& v, float vLength,
                         bool onSurface, EgocentricCoordinate* c) {
  const KinematicPath& path = GetKinematicPath(joint.joint, e);
  float tau = 0.0f, pathTotal = 0.0f;
  int k = 0;
  auto addSegment = [&](const glm::vec3& s, float sLength) {
    float cosine;
    if (onSurface) {
      cosine = 1.0f;  // v = 0: any C gives v-hat = 0; 1 keeps tau = sum |s_k| well defined
    } else if (sLength > kTinyLength) {
      cosine = std::fabs(glm::dot(v, s)) / (vLength * sLength);
      cosine = cosine > 1.0f ? 1.0f : cosine;
    } else {
      cosine = 0.0f;  // ZeroLengthBone: no direction, and |s_k| C_k = 0 either way
    }
    c->pathCosine[k++] = cosine;
    tau += sLength * cosine;
    pathTotal += sLength;
  };
  if (path.startsOnCapsuleAxis) {
    const glm::vec3 partial = surface.capsules[e - kTrunkTriangleCount].startWorld -
                              joint.capsuleAxisPoint[e - kTrunkTriangleCount];
    addSegment(partial, glm::length(partial));
  }
  for (int i = 0; i + 1 < path.boneCount; ++i) {
    const int child = Index(path.segmentChild[i]);
    addSegment(elements.boneSegment[child], elements.boneLength[child]);
  }
  if (!(pathTotal > kMinPathScale)) {
    // Every path bone has zero length: no scale to transfer; C_k = 0 makes tau' the same
    // floor on the target, so v' = v (docs/egocentric-coordinates.md).
    for (int i = 0; i < path.length; ++i) c->pathCosine[i] = 0.0f;
    return kMinPathScale;
  }
  if (!(tau > 1e-6f * pathTotal) || !(tau > kMinPathScale)) {
    // v orthogonal to every segment: fall back to C_k = 1 (tau = path length), stored in C
    // so that the target uses the same rule.
    for (int i = 0; i < path.length; ++i) c->pathCosine[i] = 1.0f;
    return pathTotal;
  }
  return tau;
}

// The rest of each entry once the joint's importance sum is known: entries below the cutoff
// are left out of the denormalisation (importanceCutoff), so their path is not walked.
void NormalizeDisplacements(const ComputeEgocentricCoordinates& stage,
                            const PoseElements& elements, const JointState& joint,
                            float importanceSum) {
  const int j = joint.joint;
  EgocentricCoordinates& out = *stage.output;
  const float cutoff = stage.importanceCutoff * importanceSum;
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    EgocentricCoordinate& c = out.entries[j][e];
    EgocentricCoordinateDebug& debug = out.debug[j][e];
    if (!c.valid) continue;
    if (c.importance < cutoff) {
      c.displacementNormalized = glm::vec3(0.0f);
      c.orientationDeviation = glm::quat(1.0f, 0, 0, 0);
      debug.kinematicPathScale = 0.0f;
      continue;
    }
    const glm::vec3 v = debug.displacementWorld;
    const float vLength = glm::length(v);
    const bool onSurface = !(vLength > kOnSurfaceFraction * stage.epsilon);
    const glm::quat& frame = elements.frames[e];
    const float tau =
        KinematicPathScale(*stage.surface, elements, joint, e, v, vLength, onSurface, &c);
    c.displacementNormalized = (glm::conjugate(frame) * v) / tau;
    c.orientationDeviation = glm::conjugate(frame) * joint.rotationWorld;  // 3.6 beta = q_e^-1 q_J
    debug.kinematicPathScale = tau;
  }
}

}  // namespace

Status ComputeEgocentricCoordinates::Run() const {
  assert(Validate().ok());
  PoseElements elements;
  PrepareBoneSegments(*pose, &elements);
  PrepareElementFrames(*surface, triangleTests, segmentFrames, &elements);
  EgocentricCoordinates& out = *output;
  JointState joint;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const HumanBone bone = EgocentricJointBone(j);
    joint.joint = j;
    joint.positionWorld = pose->positionWorld[Index(bone)];
    joint.rotationWorld = glm::normalize(pose->rotationWorld[Index(bone)]);
    joint.shape = jointRadius != nullptr ? JointEffector(effector, j) : nullptr;
    // 3.1 x on every triangle, 3.2-3.3 v and lambda of every triangle entry, in lanes.
    ClosestPointsOnTriangles(*surface, elements, &joint);
    TriangleImportances(elements, epsilon, jointRadius != nullptr ? (*jointRadius)[j] : 0.0f,
                        &joint);
    float maxImportance = 0.0f;
    int validCount = 0;
    const float importanceSum =
        ComputeReferencesAndImportances(*this, elements, &joint, &maxImportance, &validCount);
    NormalizeDisplacements(*this, elements, joint, importanceSum);
    out.importanceSum[j] = importanceSum;
    out.maxImportance[j] = maxImportance;
    out.validCount[j] = validCount;
  }
  out.importanceCutoff = importanceCutoff;
  return Status::Ok();
}

}  // namespace egomap
