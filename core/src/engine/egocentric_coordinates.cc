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

Status ComputeEgocentricCoordinates::Run() const {
  assert(Validate().ok());
  using egocentric_internal::kMinPathScale;
  using egocentric_internal::kOnSurfaceFraction;
  using egocentric_internal::kTinyLength;
  EgocentricCoordinates& out = *output;
  // Every bone segment of a kinematic path is a bone's segment from its RequiredParent.
  std::array<glm::vec3, kHumanBoneCount> boneSegment;
  std::array<float, kHumanBoneCount> boneLength;
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone parent = RequiredParent(static_cast<HumanBone>(b));
    boneSegment[b] = parent == HumanBone::kCount
                         ? glm::vec3(0.0f)
                         : pose->positionWorld[b] - pose->positionWorld[Index(parent)];
    boneLength[b] = glm::length(boneSegment[b]);
  }
  // Element frames R_e, once per pose (degenerate triangles are skipped below).
  std::array<glm::quat, kSurfaceElementCount> frames;
  std::array<bool, kSurfaceElementCount> degenerate;
  std::array<glm::vec3, kTrunkTriangleCount> triangleNormal;  // n, the same for every joint
  std::array<bool, kTrunkTriangleCount> zeroArea;  // ClosestPointOnTriangle's own test, hoisted
  // ElementFrameWorld: the triangles' posed frames, the capsules' SegmentFrameWorld (8 at once).
  const std::array<glm::quat, kLimbSegmentCount> capsuleFrames = SegmentFramesWorld(*surface);
  const TriangleTests tests =
      triangleTests != nullptr ? *triangleTests : ComputeTriangleTests(*surface);
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    degenerate[e] = e < kTrunkTriangleCount && tests.degenerate[e];
    frames[e] = degenerate[e]             ? glm::quat(1, 0, 0, 0)
                : e < kTrunkTriangleCount ? surface->triangles[e].frameWorld
                                          : capsuleFrames[e - kTrunkTriangleCount];
    if (e < kTrunkTriangleCount && !degenerate[e]) {
      const SurfaceTriangle& tri = surface->triangles[e];
      triangleNormal[e] = glm::normalize(tri.normalWorld);
      zeroArea[e] = tests.zeroArea[e];
    }
  }
  lanes::TriangleLanes triangles;
  lanes::LoadTriangleLanes(*surface, &triangles);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const HumanBone bone = EgocentricJointBone(j);
    const glm::vec3 p = pose->positionWorld[Index(bone)];
    const glm::quat rotationJoint = glm::normalize(pose->rotationWorld[Index(bone)]);
    const EffectorShape* shape = jointRadius != nullptr ? JointEffector(effector, j) : nullptr;
    // 3.1 x on every triangle at once (zero-area ones are redone one by one below).
    lanes::TrianglePointLanes closestLanes;
    lanes::ClosestPointsOnProperTriangles(p, triangles, &closestLanes);
    float importanceSum = 0.0f, maxImportance = 0.0f;
    int validCount = 0;
    std::array<glm::vec3, kLimbSegmentCount> capsuleAxisPoint;  // c of each capsule entry
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      EgocentricCoordinate& c = out.entries[j][e];
      EgocentricCoordinateDebug& debug = out.debug[j][e];
      // Field by field, not through a default-constructed temporary (docs/egocentric-coordinates.md
      // "Cost"). A valid entry sets every field below, so only an invalid one is reset (and a
      // valid one's C past its path).
      const auto reset = [&c, &debug] {
        c.importance = 0.0f;
        c.referenceNormalized = glm::vec3(0.0f);
        c.displacementNormalized = glm::vec3(0.0f);
        c.orientationDeviation = glm::quat(1.0f, 0, 0, 0);
        c.pathLength = 0;
        c.valid = false;
        debug.referencePointWorld = glm::vec3(0.0f);
        debug.displacementWorld = glm::vec3(0.0f);
        debug.normalWorld = glm::vec3(0.0f);
        debug.cosAlpha = 0.0f;
        debug.kinematicPathScale = 0.0f;
        debug.limbExtent = 0.0f;
      };
      c.pathCosine.fill(0.0f);
      c.element = static_cast<int16_t>(e);
      c.joint = static_cast<int16_t>(j);
      const KinematicPath& path = GetKinematicPath(j, e);
      if (path.length == 0) {  // the joint's own limb (or no path)
        reset();
        continue;
      }

      // 3.1 Reference point x, normal n and x-hat.
      glm::vec3 x, normal;
      glm::quat frame;
      glm::vec3 axisPoint(0.0f);  // capsules: closest axis point c
      if (e < kTrunkTriangleCount) {
        const SurfaceTriangle& tri = surface->triangles[e];
        if (degenerate[e]) {
          reset();
          continue;
        }
        if (zeroArea[e]) {
          const TrianglePoint closest =
              ClosestPointOnTriangle(p, tri.aWorld, tri.bWorld, tri.cWorld);
          x = closest.point;
          c.referenceNormalized = closest.barycentric;
        } else {
          x = glm::vec3(closestLanes.x[e], closestLanes.y[e], closestLanes.z[e]);
          c.referenceNormalized =
              glm::vec3(closestLanes.u[e], closestLanes.v[e], closestLanes.w[e]);
        }
        normal = triangleNormal[e];
        frame = frames[e];
      } else {
        const SurfaceCapsule& cap = surface->capsules[e - kTrunkTriangleCount];
        frame = frames[e];
        // On the axis (CoincidentCapsuleAxis) the radial direction is the frame's +Z (front).
        const CapsuleProjection projection = ProjectOnCapsule(p, cap);
        axisPoint = projection.axisPoint;
        x = projection.point;
        normal = projection.normal;
        const glm::vec3 radialLocal = glm::conjugate(frame) * normal;
        const float sinTheta = glm::clamp(radialLocal.y, -1.0f, 1.0f);
        c.referenceNormalized =
            glm::vec3(projection.t, std::atan2(radialLocal.x, radialLocal.z), std::asin(sinTheta));
      }

      // 3.2 Displacement and angle to the normal; 3.3 importance.
      const glm::vec3 v = p - x;
      const float vLength = glm::length(v);
      const bool onSurface = !(vLength > kOnSurfaceFraction * epsilon);
      const float cosAlpha = onSurface ? 1.0f : glm::dot(normal, v) / vLength;
      const float orthogonality = onSurface ? 1.0f : OrthogonalityImportance(cosAlpha, epsilon);
      float extent = jointRadius != nullptr ? (*jointRadius)[j] : 0.0f;
      if (shape != nullptr && vLength > kTinyLength)  // toward the element: -v in the joint frame
        extent = EffectorExtent(*shape, glm::conjugate(rotationJoint) * (v / -vLength));
      debug.limbExtent = extent;
      const float proximityLength = jointRadius != nullptr ? std::max(0.0f, vLength - extent) : vLength;
      c.importance = ProximityImportance(proximityLength, epsilon) * orthogonality;
      c.pathLength = static_cast<uint8_t>(path.length);
      c.valid = true;
      if (e >= kTrunkTriangleCount) capsuleAxisPoint[e - kTrunkTriangleCount] = axisPoint;

      debug.referencePointWorld = x;
      debug.displacementWorld = v;
      debug.normalWorld = normal;
      debug.cosAlpha = cosAlpha;

      importanceSum += c.importance;
      if (c.importance > maxImportance) maxImportance = c.importance;
      ++validCount;
    }
    // The rest of each entry once the joint's importance sum is known: entries below the cutoff
    // are left out of the denormalisation (importanceCutoff), so their path is not walked.
    const float cutoff = importanceCutoff * importanceSum;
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
      const KinematicPath& path = GetKinematicPath(j, e);
      const glm::vec3 v = debug.displacementWorld;
      const float vLength = glm::length(v);
      const bool onSurface = !(vLength > kOnSurfaceFraction * epsilon);
      const glm::quat& frame = frames[e];

      // 3.5 Kinematic path: C_k = |cos alpha_k| and tau = sum |s_k| C_k.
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
        c.pathCosine[k++] = cosine;
        tau += sLength * cosine;
        pathTotal += sLength;
      };
      if (path.startsOnCapsuleAxis) {
        const glm::vec3 partial = surface->capsules[e - kTrunkTriangleCount].startWorld -
                                  capsuleAxisPoint[e - kTrunkTriangleCount];
        addSegment(partial, glm::length(partial));
      }
      for (int i = 0; i + 1 < path.boneCount; ++i) {
        const int child = Index(path.segmentChild[i]);
        addSegment(boneSegment[child], boneLength[child]);
      }
      if (!(pathTotal > kMinPathScale)) {
        // Every path bone has zero length: no scale to transfer; C_k = 0 makes tau' the same
        // floor on the target, so v' = v (docs/egocentric-coordinates.md).
        for (int i = 0; i < path.length; ++i) c.pathCosine[i] = 0.0f;
        tau = kMinPathScale;
      } else if (!(tau > 1e-6f * pathTotal) || !(tau > kMinPathScale)) {
        // v orthogonal to every segment: fall back to C_k = 1 (tau = path length), stored in C
        // so that the target uses the same rule.
        for (int i = 0; i < path.length; ++i) c.pathCosine[i] = 1.0f;
        tau = pathTotal;
      }

      c.displacementNormalized = (glm::conjugate(frame) * v) / tau;
      c.orientationDeviation = glm::conjugate(frame) * rotationJoint;  // 3.6 beta = q_e^-1 q_J
      debug.kinematicPathScale = tau;
    }
    out.importanceSum[j] = importanceSum;
    out.maxImportance[j] = maxImportance;
    out.validCount[j] = validCount;
  }
  out.importanceCutoff = importanceCutoff;
  return Status::Ok();
}

}  // namespace egomap
