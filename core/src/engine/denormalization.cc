// Denormalisation of egocentric coordinates on the target (METHOD.md section 4).
#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <string>

#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "engine/egocentric_planes.h"
#include "lanes.h"

namespace egomap {

namespace {

void AppendError(std::string* errors, const std::string& message) {
  if (!errors->empty()) *errors += "; ";
  *errors += message;
}

// The radial direction of a capsule entry in its axis frame: phi around +Y from +Z toward +X,
// theta toward +Y. A function of the source's angles only, so a rerun on the same coordinates
// reuses it (reuseTrunkEntries) instead of calling sincos again.
glm::vec3 CapsuleRadialLocal(const glm::vec3& referenceNormalized) {
  const float phi = referenceNormalized.y, theta = referenceNormalized.z;
  return glm::vec3(std::cos(theta) * std::sin(phi), std::sin(theta),
                   std::cos(theta) * std::cos(phi));
}

// A capsule's x': the axis point at t, then the radial direction in the target's axis frame, at
// the target radius.
glm::vec3 CapsulePointInFrame(const SurfaceCapsule& cap, float t, const glm::vec3& radialLocal,
                              const glm::quat& frame) {
  const glm::vec3 axisPoint = cap.startWorld + t * (cap.endWorld - cap.startWorld);
  return axisPoint + cap.radius * (frame * radialLocal);
}

// x' with the element frame given (computed once per pose by the stage).
glm::vec3 ReferencePointInFrame(const PosedSurface& surface, int element,
                                const glm::vec3& referenceNormalized, const glm::quat& frame) {
  if (element >= 0 && element < kTrunkTriangleCount) {
    const SurfaceTriangle& tri = surface.triangles[element];
    return referenceNormalized.x * tri.aWorld + referenceNormalized.y * tri.bWorld +
           referenceNormalized.z * tri.cWorld;
  }
  if (element < kTrunkTriangleCount || element >= kSurfaceElementCount) return glm::vec3(0.0f);
  // Capsule: the axis point at t, then the radial direction (phi around +Y from +Z toward +X,
  // theta toward +Y) in the target's axis frame, at the target radius.
  return CapsulePointInFrame(surface.capsules[element - kTrunkTriangleCount],
                             referenceNormalized.x, CapsuleRadialLocal(referenceNormalized), frame);
}

}  // namespace

glm::vec3 DenormalizeReferencePoint(const PosedSurface& surface, int element,
                                    const glm::vec3& referenceNormalized) {
  const bool capsule = element >= kTrunkTriangleCount && element < kSurfaceElementCount;
  return ReferencePointInFrame(
      surface, element, referenceNormalized,
      capsule ? ElementFrameWorld(surface, element) : glm::quat(1, 0, 0, 0));
}

namespace {

// tau' with the target's bone lengths, precomputed per pose when `boneLength` is given.
float PathScale(const HumanoidPose& pose, const PosedSurface& surface, const KinematicPath& path,
                int element, const EgocentricCoordinate& coordinate,
                const std::array<float, kHumanBoneCount>* boneLength) {
  float tau = 0.0f;
  int k = 0;
  if (path.startsOnCapsuleAxis) {
    // The partial axis segment: from the axis point at t to the capsule start, |s'_0| = t L'.
    const SurfaceCapsule& cap = surface.capsules[element - kTrunkTriangleCount];
    tau += std::fabs(coordinate.referenceNormalized.x) *
           glm::length(cap.endWorld - cap.startWorld) * coordinate.pathCosine[k++];
  }
  for (int i = 0; i + 1 < path.boneCount && k < kMaxKinematicPath; ++i) {
    const float length = boneLength != nullptr
                             ? (*boneLength)[Index(path.segmentChild[i])]
                             : glm::length(pose.positionWorld[Index(path.bones[i + 1])] -
                                           pose.positionWorld[Index(path.bones[i])]);
    tau += length * coordinate.pathCosine[k++];
  }
  return tau > egocentric_internal::kMinPathScale ? tau : egocentric_internal::kMinPathScale;
}

// The kinematic paths as the denormalisation reads them, 11 bytes per (joint, element) instead of
// the 80 of KinematicPath: the whole table stays in L1 next to the coordinates.
struct CompactPath {
  uint8_t length = 0;        // n, as KinematicPath::length
  bool capsuleAxis = false;  // segment 0 is the partial capsule axis segment
  uint8_t boneSegments = 0;  // bone segments read after it (at most kMaxKinematicPath in all)
  std::array<uint8_t, kMaxKinematicPath> segmentBone{};  // Index(segmentChild[i])
};
static_assert(kHumanBoneCount < 256, "bone indices fit a byte");
static_assert(kSurfaceElementCount < 256, "element ids fit a byte (collectedElements)");

using CompactPathTable =
    std::array<std::array<CompactPath, kSurfaceElementCount>, kEgocentricJointCount>;

const CompactPathTable& GetCompactPaths() {
  static const CompactPathTable table = [] {
    CompactPathTable t;
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        const KinematicPath& path = GetKinematicPath(j, e);
        CompactPath& c = t[j][e];
        c.length = static_cast<uint8_t>(path.length);
        c.capsuleAxis = path.startsOnCapsuleAxis;
        int k = path.startsOnCapsuleAxis ? 1 : 0;
        for (int i = 0; i + 1 < path.boneCount && k < kMaxKinematicPath; ++i, ++k)
          c.segmentBone[c.boneSegments++] = static_cast<uint8_t>(Index(path.segmentChild[i]));
      }
    }
    return t;
  }();
  return table;
}

// PathScale over a CompactPath with the per-pose bone lengths: the same sum in the same order.
float CompactPathScale(const PosedSurface& surface, const CompactPath& path, int element,
                       const EgocentricCoordinate& coordinate,
                       const std::array<float, kHumanBoneCount>& boneLength) {
  float tau = 0.0f;
  int k = 0;
  if (path.capsuleAxis) {
    const SurfaceCapsule& cap = surface.capsules[element - kTrunkTriangleCount];
    tau += std::fabs(coordinate.referenceNormalized.x) *
           glm::length(cap.endWorld - cap.startWorld) * coordinate.pathCosine[k++];
  }
  for (int i = 0; i < path.boneSegments; ++i)
    tau += boneLength[path.segmentBone[i]] * coordinate.pathCosine[k++];
  return tau > egocentric_internal::kMinPathScale ? tau : egocentric_internal::kMinPathScale;
}

// CompactPathScale (with the capsule's axis length `axisLength`) and tau of the source from its
// bone lengths in one walk of the path: the same two sums in the same order, sharing the loop and
// the loads of C_k. A capsule's partial axis segment on the source is t times the
// capsule's bone (the capsule runs from its start bone to its end bone).
void PathScales(const CompactPath& path, const EgocentricCoordinate& coordinate,
                const std::array<float, kHumanBoneCount>& targetLength,
                const std::array<float, kHumanBoneCount>& sourceLength, float axisLength,
                float sourceAxisLength, float* tauOut, float* tauSourceOut) {
  float tau = 0.0f, tauSource = 0.0f;
  int k = 0;
  if (path.capsuleAxis) {
    const float partial = std::fabs(coordinate.referenceNormalized.x);
    tau += partial * axisLength * coordinate.pathCosine[0];
    tauSource += partial * sourceAxisLength * coordinate.pathCosine[0];
    k = 1;
  }
  for (int i = 0; i < path.boneSegments; ++i, ++k) {
    const int bone = path.segmentBone[i];
    const float cosine = coordinate.pathCosine[k];
    tau += targetLength[bone] * cosine;
    tauSource += sourceLength[bone] * cosine;
  }
  *tauOut = tau > egocentric_internal::kMinPathScale ? tau : egocentric_internal::kMinPathScale;
  *tauSourceOut = tauSource > egocentric_internal::kMinPathScale
                      ? tauSource
                      : egocentric_internal::kMinPathScale;
}

}  // namespace

const EffectorShape* JointEffector(const std::array<EffectorShape, kEffectorCount>* effector,
                                   int joint) {
  if (effector == nullptr || joint < 0 || joint >= kEgocentricJointCount || !IsEndJoint(joint))
    return nullptr;
  const EffectorShape& shape = (*effector)[Index(EgocentricJointLimb(joint))];
  return shape.calibrated ? &shape : nullptr;
}

float EgocentricJointRadius(const std::array<float, kLimbSegmentCount>& capsuleRadius, int joint) {
  if (joint < 0 || joint >= kEgocentricJointCount) return 0.0f;
  const Limb limb = EgocentricJointLimb(joint);
  const float lower = capsuleRadius[Index(LowerSegment(limb))];
  if (IsEndJoint(joint)) return lower;
  return std::max(lower, capsuleRadius[Index(UpperSegment(limb))]);
}

std::array<float, kHumanBoneCount> BoneLengths(const HumanoidPose& pose) {
  std::array<float, kHumanBoneCount> length{};
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone parent = RequiredParent(static_cast<HumanBone>(b));
    length[b] = parent == HumanBone::kCount
                    ? 0.0f
                    : glm::length(pose.positionWorld[b] - pose.positionWorld[Index(parent)]);
  }
  return length;
}

float KinematicPathScale(const HumanoidPose& pose, const PosedSurface& surface, int joint,
                         int element, const EgocentricCoordinate& coordinate) {
  return PathScale(pose, surface, GetKinematicPath(joint, element), element, coordinate, nullptr);
}

glm::quat WeightedQuaternionAverage(const glm::quat* rotations, const float* weights, int count) {
  // Reference: the heaviest rotation; the hemisphere-aligned weighted sum starts the power
  // iteration on M = sum w q q^T / |q|^2 (sign-invariant, so q and -q count the same; dividing by
  // |q|^2 instead of normalising each q saves a square root per term).
  int best = -1;
  for (int i = 0; i < count; ++i)
    if (weights[i] > 0.0f && (best < 0 || weights[i] > weights[best])) best = i;
  if (best < 0) return glm::quat(1, 0, 0, 0);
  const glm::quat reference = glm::normalize(rotations[best]);
  glm::quat sum(0, 0, 0, 0);
  for (int i = 0; i < count; ++i) {
    if (!(weights[i] > 0.0f)) continue;
    const glm::quat& qi = rotations[i];
    const float scale = weights[i] / std::sqrt(glm::dot(qi, qi));
    sum += (glm::dot(qi, reference) < 0.0f ? -scale : scale) * qi;
  }
  const float sumLength = glm::length(sum);
  glm::quat q = sumLength > 1e-6f ? sum / sumLength : reference;
  // Clustered candidates (the usual case) converge in one or two steps.
  for (int iteration = 0; iteration < 2; ++iteration) {
    glm::quat next(0, 0, 0, 0);
    for (int i = 0; i < count; ++i) {
      if (!(weights[i] > 0.0f)) continue;
      const glm::quat& qi = rotations[i];
      next += (weights[i] * glm::dot(qi, q) / glm::dot(qi, qi)) * qi;
    }
    const float nextLength = glm::length(next);
    if (!(nextLength > 1e-6f)) break;
    q = next / nextLength;
  }
  return SameHemisphere(q, reference);
}

namespace {

// WeightedQuaternionAverage over the listed entries of unit quaternions (the normalised candidates
// q'_e beta): |q|^2 is 1 up to rounding, so the 1/|q|^2 factors are left out (a change of ~1e-7
// in the result), and entries of zero weight are not visited at all.
glm::quat AverageUnitQuaternions(const glm::quat* rotations, const float* weights,
                                 const int* entries, int count) {
  // The heaviest entry (the first of equals), its weight kept in a register.
  int best = -1;
  float bestWeight = 0.0f;
  for (int n = 0; n < count; ++n) {
    const int i = entries[n];
    if (weights[i] > bestWeight) {
      best = i;
      bestWeight = weights[i];
    }
  }
  if (best < 0) return glm::quat(1, 0, 0, 0);
  const glm::quat reference = glm::normalize(rotations[best]);
  glm::quat sum(0, 0, 0, 0);
  for (int n = 0; n < count; ++n) {
    const int i = entries[n];
    const glm::quat& qi = rotations[i];
    sum += (glm::dot(qi, reference) < 0.0f ? -weights[i] : weights[i]) * qi;
  }
  const float sumLength = glm::length(sum);
  glm::quat q = sumLength > 1e-6f ? sum / sumLength : reference;
  for (int iteration = 0; iteration < 2; ++iteration) {
    glm::quat next(0, 0, 0, 0);
    for (int n = 0; n < count; ++n) {
      const int i = entries[n];
      const glm::quat& qi = rotations[i];
      next += (weights[i] * glm::dot(qi, q)) * qi;
    }
    const float nextLength = glm::length(next);
    if (!(nextLength > 1e-6f)) break;
    q = next / nextLength;
  }
  return SameHemisphere(q, reference);
}

}  // namespace

Status DenormalizeEgocentricCoordinates::Validate() const {
  std::string errors;
  if (pose == nullptr) AppendError(&errors, "pose is null");
  if (surface == nullptr) AppendError(&errors, "surface is null");
  if (coordinates == nullptr) AppendError(&errors, "coordinates is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (pose != nullptr) egocentric_internal::ValidatePose(*pose, "pose", &errors);
  if (surface != nullptr) egocentric_internal::ValidateSurface(*surface, "surface", &errors);
  if (coordinates != nullptr) {
    const float cutoff = coordinates->importanceCutoff;
    if (!(cutoff >= 0.0f && cutoff < 0.5f))
      AppendError(&errors, "coordinates->importanceCutoff must be in [0, 0.5)");
  }
  if (coordinates != nullptr) {
    // NaN and infinity propagate through a sum: one cheap pass, then locate the culprit.
    float total = 0.0f;
    for (const auto& joint : coordinates->entries) {
      for (const EgocentricCoordinate& c : joint) {
        if (!c.valid) continue;
        total += c.importance + c.referenceNormalized.x + c.referenceNormalized.y +
                 c.referenceNormalized.z + c.displacementNormalized.x + c.displacementNormalized.y +
                 c.displacementNormalized.z + c.orientationDeviation.w + c.orientationDeviation.x +
                 c.orientationDeviation.y + c.orientationDeviation.z;
      }
    }
    if (!std::isfinite(total)) {
      for (int j = 0; j < kEgocentricJointCount; ++j) {
        for (int e = 0; e < kSurfaceElementCount; ++e) {
          const EgocentricCoordinate& c = coordinates->entries[j][e];
          if (c.valid &&
              !(std::isfinite(c.importance) && IsFinite(c.referenceNormalized) &&
                IsFinite(c.displacementNormalized) && IsFinite(c.orientationDeviation))) {
            AppendError(&errors, "coordinates.entries[" + std::to_string(j) + "][" +
                                     std::to_string(e) + "] has non-finite values");
          }
        }
      }
    }
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      if (!std::isfinite(coordinates->importanceSum[j]) || coordinates->importanceSum[j] < 0.0f) {
        AppendError(&errors, "coordinates.importanceSum[" + std::to_string(j) +
                                 "] is negative or not finite");
      }
    }
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("DenormalizeEgocentricCoordinates: " + errors);
}

namespace {

// Where the source hand's outline crosses the element (|v| < r_J,e: the fingers through the crude
// surface) by this many wrist radii or more, its candidate takes the wrist sphere's gap as a floor
// (docs/choices.md "A hand whose outline crosses the element").
constexpr float kCrossingBand = 1.0f;

// The share of the wrist sphere's floor in an effector entry, from the source alone so both sides
// read it alike: 0 while the outline is outside the element (|v| >= r_J,e), smoothstep up to 1
// where it crosses by kCrossingBand r_J.
float CrossingShare(float distanceSource, float extentSource, float wristSource) {
  const float band = kCrossingBand * wristSource;
  if (!(band > 0.0f)) return distanceSource < extentSource ? 1.0f : 0.0f;
  const float t = std::min(1.0f, std::max(0.0f, (extentSource - distanceSource) / band));
  return t * t * (3.0f - 2.0f * t);
}

// r_J and r'_J of each used entry of joint j (the surface gap): the joints' limb radii, or, for a
// hand / foot with shapes on both sides, each effector's extent toward the element, in the
// direction u = -beta^-1 v-hat / |v-hat| of the joint's own frame (beta^-1 v-hat = q_J^-1 v / tau),
// with each entry's CrossingShare in `crossing`. Returns whether the extents were read.
bool EntryLimbRadii(const DenormalizeEgocentricCoordinates& stage, int j, const int* elements,
                    int used, const float* lengthSquared, const float* tauSource,
                    std::array<float, kSurfaceElementCount>* radiusSource,
                    std::array<float, kSurfaceElementCount>* radiusTarget,
                    std::array<float, kSurfaceElementCount>* crossing) {
  const float jointSource = (*stage.sourceJointRadius)[j];
  const float jointTarget = (*stage.targetJointRadius)[j];
  const EffectorShape* source = JointEffector(stage.sourceEffector, j);
  const EffectorShape* target = JointEffector(stage.targetEffector, j);
  if (source == nullptr || target == nullptr) {
    for (int n = 0; n < used; ++n) {
      (*radiusSource)[n] = jointSource;
      (*radiusTarget)[n] = jointTarget;
    }
    return false;
  }
  for (int n = 0; n < used; ++n) {
    const EgocentricCoordinate& c = stage.coordinates->entries[j][elements[n]];
    if (!(lengthSquared[n] > egocentric_internal::kTinyLength * egocentric_internal::kTinyLength)) {
      // v = 0: the joint on the element; the direction (and so the extent) does not matter.
      (*radiusSource)[n] = jointSource;
      (*radiusTarget)[n] = jointTarget;
      (*crossing)[n] = 0.0f;
      continue;
    }
    const glm::vec3 u =
        (glm::conjugate(c.orientationDeviation) * c.displacementNormalized) *
        (-1.0f / std::sqrt(lengthSquared[n]));
    (*radiusSource)[n] = EffectorExtent(*source, u);
    (*radiusTarget)[n] = EffectorExtent(*target, u);
    (*crossing)[n] = CrossingShare(tauSource[n] * std::sqrt(lengthSquared[n]), (*radiusSource)[n],
                                   jointSource);
  }
  return true;
}

// d' of the surface gap for one pair of radii: d tau'/tau + fade (r' - r tau'/tau), the radius term
// fading (smoothstep) where the source limb is inside the element (d < r). Both sides of the
// branch are computed and selected: the loops that call it vectorise.
inline float SurfaceGapDistance(float distanceSource, float ratio, float radiusSource,
                                float radiusTarget) {
  const float x = distanceSource / radiusSource;
  const float smooth = x * x * (3.0f - 2.0f * x);
  const float fade = lanes::Select(distanceSource < radiusSource, smooth, 1.0f);
  return distanceSource * ratio + fade * (radiusTarget - radiusSource * ratio);
}

}  // namespace

namespace {

// The target's elements once per pose: frames R'_e, which triangles are usable (degenerate ones
// on the target are not), and the capsule axis lengths |s'_0| / t with the source's capsule bones.
struct TargetElements {
  std::array<glm::quat, kSurfaceElementCount> frames;
  std::array<bool, kSurfaceElementCount> usable;
  std::array<float, kLimbSegmentCount> axisLength{}, sourceAxisLength{};
};

// The usable entries of one joint (valid on the source, non-degenerate on the target) in
// structure-of-arrays form: the square roots and divisions, which bound this stage, then run four
// entries to an SSE2 (or WASM) instruction in the plain loops; the same IEEE operations in the
// same order per entry, so the results are bit for bit those of one entry at a time.
struct JointEntries {
  std::array<int, kSurfaceElementCount> usedElements;
  std::array<float, kSurfaceElementCount> importance, tau, tauSource, lengthSquared, scale;
  float importanceSum = 0.0f;
  int used = 0;
};

void PrepareTargetElements(const DenormalizeEgocentricCoordinates& stage, bool surfaceGap,
                           TargetElements* elements) {
  const PosedSurface& surface = *stage.surface;
  // ElementFrameWorld: the triangles' posed frames, the capsules' SegmentFrameWorld (8 at once).
  const std::array<glm::quat, kLimbSegmentCount> capsuleFrames =
      stage.segmentFrames != nullptr ? *stage.segmentFrames : SegmentFramesWorld(surface);
  const TriangleTests tests =
      stage.triangleTests != nullptr ? *stage.triangleTests : ComputeTriangleTests(surface);
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    const bool usable = e >= kTrunkTriangleCount || !tests.degenerate[e];
    elements->usable[e] = usable;
    // Reused trunk entries do not need their frame.
    const bool needed = usable && !(stage.reuseTrunkEntries && e < kTrunkTriangleCount);
    elements->frames[e] = !needed                   ? glm::quat(1, 0, 0, 0)
                          : e < kTrunkTriangleCount ? surface.triangles[e].frameWorld
                                                    : capsuleFrames[e - kTrunkTriangleCount];
  }
  if (!surfaceGap) return;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const SurfaceCapsule& cap = surface.capsules[s];
    elements->axisLength[s] = glm::length(cap.endWorld - cap.startWorld);
    elements->sourceAxisLength[s] =
        (*stage.sourceBoneLength)[Index(SegmentEndBone(static_cast<LimbSegment>(s)))];
  }
}

// The entries of joint j that take part, with tau' (and tau of the source for the surface gap),
// |v-hat|^2 and their weight; the others' outputs are zeroed. Negligible entries (docs/choices.md
// "Importance cutoff") are below the coordinates' cutoff share of the joint's importance sum on
// the source; a cutoff of 0 keeps every entry.
void CollectEntries(const DenormalizeEgocentricCoordinates& stage, const TargetElements& elements,
                    const std::array<float, kHumanBoneCount>& boneLength, bool surfaceGap, int j,
                    JointEntries* entries) {
  const CompactPathTable& paths = GetCompactPaths();
  const EgocentricCoordinates& coordinates = *stage.coordinates;
  EgocentricTargets& out = *stage.output;
  auto& weights = out.normalizedImportance[j];
  auto& collected = out.collectedElements[j];
  const float cutoff = coordinates.importanceCutoff * coordinates.importanceSum[j];
  float importanceSum = 0.0f;
  int used = 0;
  auto collect = [&](int e, const EgocentricCoordinate& c, const CompactPath& path) {
    // 4: tau' = sum |s'_k| C_k (and tau of the source for the surface gap).
    if (surfaceGap) {
      const int capsule = e < kTrunkTriangleCount ? 0 : e - kTrunkTriangleCount;
      PathScales(path, c, boneLength, *stage.sourceBoneLength, elements.axisLength[capsule],
                 elements.sourceAxisLength[capsule], &entries->tau[used],
                 &entries->tauSource[used]);
    } else {
      entries->tau[used] = CompactPathScale(*stage.surface, path, e, c, boneLength);
      entries->tauSource[used] = 1.0f;
    }
    entries->lengthSquared[used] = glm::dot(c.displacementNormalized, c.displacementNormalized);
    // Entries between the cutoff and twice it fade in (smoothstep), so none jumps in or out.
    float weight = c.importance;
    if (weight < 2.0f * cutoff) {
      const float t = (weight - cutoff) / cutoff;
      weight *= t * t * (3.0f - 2.0f * t);
    }
    weights[e] = weight;
    entries->importance[used] = weight;
    importanceSum += weight;
    entries->usedElements[used++] = e;
  };
  if (stage.reuseTrunkEntries) {
    // Rerun on the same coordinates and trunk: the entries of the previous run, in its order
    // (collectedElements); those it left out have their zeros in `output` already.
    const int count = out.collectedCount[j];
    for (int n = 0; n < count; ++n) {
      const int e = collected[n];
      collect(e, coordinates.entries[j][e], paths[j][e]);
    }
  } else {
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& c = coordinates.entries[j][e];
      const CompactPath& path = paths[j][e];
      if (!c.valid || path.length != c.pathLength || !elements.usable[e] || c.importance < cutoff) {
        out.referencePointWorld[j][e] = glm::vec3(0.0f);
        out.candidatePositionWorld[j][e] = glm::vec3(0.0f);
        out.candidateRotationWorld[j][e] = glm::quat(1, 0, 0, 0);
        out.displacementPerScaleWorld[j][e] = glm::vec3(0.0f);
        weights[e] = 0.0f;
        continue;
      }
      collected[used] = static_cast<uint8_t>(e);
      collect(e, c, path);
    }
    out.collectedCount[j] = used;
  }
  entries->importanceSum = importanceSum;
  entries->used = used;
}

// The scale of v-hat in v' = scale R'_e v-hat: tau', or with the surface gap |v| = tau |v-hat|
// and the gap |v| - r_J scaled with the path and the target's limb radius:
// d' = |v| tau'/tau + (r'_J - r_J tau'/tau). Where the source limb is inside the element
// (|v| < r_J) the radius term fades out (smoothstep), so d' -> 0 with |v| and the direction of a
// vanishing v never matters; never through the element (docs/choices.md "Surface gap"). Both
// sides of every branch are computed and selected: the loop vectorises.
void DisplacementScales(const DenormalizeEgocentricCoordinates& stage, bool surfaceGap, int j,
                        JointEntries* entries) {
  const int used = entries->used;
  if (!surfaceGap) {
    for (int n = 0; n < used; ++n) entries->scale[n] = entries->tau[n];
    return;
  }
  std::array<float, kSurfaceElementCount> radiusSource, radiusTarget, crossing, gap;
  const bool extents =
      EntryLimbRadii(stage, j, entries->usedElements.data(), used, entries->lengthSquared.data(),
                     entries->tauSource.data(), &radiusSource, &radiusTarget, &crossing);
  for (int n = 0; n < used; ++n) {
    const float distanceSource = entries->tauSource[n] * std::sqrt(entries->lengthSquared[n]);
    gap[n] = SurfaceGapDistance(distanceSource, entries->tau[n] / entries->tauSource[n],
                                radiusSource[n], radiusTarget[n]);
  }
  if (extents) {
    // A hand whose outline crosses the element on the source: its extents' gap is mostly faded
    // out there, so the wrist sphere's gap is a floor, taken by the crossing share.
    const float wristSource = (*stage.sourceJointRadius)[j];
    const float wristTarget = (*stage.targetJointRadius)[j];
    for (int n = 0; n < used; ++n) {
      const float distanceSource = entries->tauSource[n] * std::sqrt(entries->lengthSquared[n]);
      const float wristGap = SurfaceGapDistance(
          distanceSource, entries->tau[n] / entries->tauSource[n], wristSource, wristTarget);
      const float below = wristGap - gap[n];
      gap[n] += crossing[n] * lanes::Select(0.0f < below, below, 0.0f);
    }
  }
  for (int n = 0; n < used; ++n) {
    const float lengthNormalized = std::sqrt(entries->lengthSquared[n]);
    const float distance = lanes::Select(0.0f < gap[n], gap[n], 0.0f);  // std::max(0, gap)
    const float gapScale = distance / lengthNormalized;
    entries->scale[n] =
        lanes::Select(lengthNormalized > egocentric_internal::kTinyLength, gapScale,
                      entries->tau[n]);
  }
}

// x' = e'(x-hat), v' = scale R'_e v-hat, p'_e = x' + v'; and q'_e beta, normalised, where the
// joint takes rotations.
void PlaceCandidates(const DenormalizeEgocentricCoordinates& stage, const TargetElements& elements,
                     const JointEntries& entries, int j, bool rotations) {
  EgocentricTargets& out = *stage.output;
  auto& referencePoint = out.referencePointWorld[j];
  auto& candidatePosition = out.candidatePositionWorld[j];
  auto& candidateRotation = out.candidateRotationWorld[j];
  auto& displacementPerScale = out.displacementPerScaleWorld[j];
  const int used = entries.used;
  std::array<glm::quat, kSurfaceElementCount> rotation;
  std::array<float, kSurfaceElementCount> rotationLengthSquared;
  int rotationCount = 0;
  for (int n = 0; n < used; ++n) {
    const int e = entries.usedElements[n];
    if (stage.reuseTrunkEntries && e < kTrunkTriangleCount) {
      // Same triangle, same coordinates: x', R'_e v-hat and q'_e beta are in `output` already.
      candidatePosition[e] = referencePoint[e] + entries.scale[n] * displacementPerScale[e];
      continue;
    }
    const EgocentricCoordinate& c = stage.coordinates->entries[j][e];
    const glm::quat& frame = elements.frames[e];
    glm::vec3 x;
    if (e < kTrunkTriangleCount) {
      x = ReferencePointInFrame(*stage.surface, e, c.referenceNormalized, frame);
    } else {
      // Same coordinates in a rerun: the radial direction of the first run (exact, no sincos).
      const int s = e - kTrunkTriangleCount;
      glm::vec3& radialLocal = out.capsuleRadialLocal[j][s];
      if (!stage.reuseTrunkEntries) radialLocal = CapsuleRadialLocal(c.referenceNormalized);
      x = CapsulePointInFrame(stage.surface->capsules[s], c.referenceNormalized.x, radialLocal,
                              frame);
    }
    const glm::vec3 direction = frame * c.displacementNormalized;
    referencePoint[e] = x;
    displacementPerScale[e] = direction;
    candidatePosition[e] = x + entries.scale[n] * direction;
    if (rotations) {
      const glm::quat q = frame * c.orientationDeviation;
      rotation[rotationCount] = q;
      rotationLengthSquared[rotationCount++] = glm::dot(q, q);
    } else {
      candidateRotation[e] = glm::quat(1, 0, 0, 0);
    }
  }
  if (rotationCount == 0) return;
  // glm::normalize(q) = q / |q| as q * (1 / |q|), the identity for |q| <= 0.
  std::array<float, kSurfaceElementCount> length, inverseLength;
  for (int n = 0; n < rotationCount; ++n) {
    length[n] = std::sqrt(rotationLengthSquared[n]);
    inverseLength[n] = 1.0f / length[n];
  }
  int r = 0;
  for (int n = 0; n < used; ++n) {
    const int e = entries.usedElements[n];
    if (stage.reuseTrunkEntries && e < kTrunkTriangleCount) continue;
    const glm::quat& q = rotation[r];
    candidateRotation[e] = length[r] <= 0.0f
                               ? glm::quat(1, 0, 0, 0)
                               : glm::quat(q.w * inverseLength[r], q.x * inverseLength[r],
                                           q.y * inverseLength[r], q.z * inverseLength[r]);
    ++r;
  }
}

// p'_J = sum lambda-hat p'_e over the usable entries, and the averaged rotation; the
// base-retargeted joint where there is nothing to map from.
void BlendCandidates(const DenormalizeEgocentricCoordinates& stage, const JointEntries& entries,
                     int j, bool rotations) {
  EgocentricTargets& out = *stage.output;
  const HumanBone bone = EgocentricJointBone(j);
  auto& weights = out.normalizedImportance[j];
  const int used = entries.used;
  out.usedCount[j] = used;
  out.maxImportance[j] = stage.coordinates->maxImportance[j];
  if (used == 0 || !(entries.importanceSum > 0.0f)) {
    for (int e = 0; e < kSurfaceElementCount; ++e) weights[e] = 0.0f;
    out.usedCount[j] = 0;
    out.positionWorld[j] = stage.pose->positionWorld[Index(bone)];
    out.rotationWorld[j] = glm::normalize(stage.pose->rotationWorld[Index(bone)]);
    return;
  }
  std::array<float, kSurfaceElementCount> normalized;
  for (int n = 0; n < used; ++n) normalized[n] = entries.importance[n] / entries.importanceSum;
  glm::vec3 position(0.0f);
  for (int n = 0; n < used; ++n) {
    const int e = entries.usedElements[n];
    weights[e] = normalized[n];
    position += normalized[n] * out.candidatePositionWorld[j][e];
  }
  out.positionWorld[j] = position;
  out.rotationWorld[j] =
      rotations ? AverageUnitQuaternions(out.candidateRotationWorld[j].data(), weights.data(),
                                         entries.usedElements.data(), used)
                : glm::normalize(stage.pose->rotationWorld[Index(bone)]);
}

}  // namespace

Status DenormalizeEgocentricCoordinates::Run() const {
  assert(Validate().ok());
  const std::array<float, kHumanBoneCount> boneLength = BoneLengths(*pose);
  const bool surfaceGap =
      sourceJointRadius != nullptr && targetJointRadius != nullptr && sourceBoneLength != nullptr;
  TargetElements elements;
  PrepareTargetElements(*this, surfaceGap, &elements);
  JointEntries entries;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const bool rotations = midJointRotations || IsEndJoint(j);
    CollectEntries(*this, elements, boneLength, surfaceGap, j, &entries);
    DisplacementScales(*this, surfaceGap, j, &entries);
    PlaceCandidates(*this, elements, entries, j, rotations);
    BlendCandidates(*this, entries, j, rotations);
  }
  return Status::Ok();
}

}  // namespace egomap
