// Trunk clearance of the upper arms (docs/choices.md "Trunk clearance").
#include "engine/trunk_clearance.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>

#include "engine/egocentric_coordinates.h"
#include "engine/geometry.h"

namespace egomap {
namespace {

void AppendError(std::string* errors, const std::string& message) {
  if (!errors->empty()) *errors += "; ";
  *errors += message;
}

}  // namespace

Status ComputeTrunkClearance::Validate() const {
  std::string errors;
  if (sourceSurface == nullptr) AppendError(&errors, "sourceSurface is null");
  if (targetSurface == nullptr) AppendError(&errors, "targetSurface is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (!(std::isfinite(sourceHeight) && sourceHeight > 0.0f))
    AppendError(&errors, "sourceHeight must be positive and finite");
  if (!(std::isfinite(targetHeight) && targetHeight > 0.0f))
    AppendError(&errors, "targetHeight must be positive and finite");
  if (!(std::isfinite(activationGap) && activationGap >= 0.0f))
    AppendError(&errors, "activationGap must be finite and >= 0");
  if (sourceSurface != nullptr)
    egocentric_internal::ValidateSurface(*sourceSurface, "sourceSurface", &errors);
  if (targetSurface != nullptr)
    egocentric_internal::ValidateSurface(*targetSurface, "targetSurface", &errors);
  if (errors.empty()) return Status::Ok();
  return Status::Error("ComputeTrunkClearance: " + errors);
}

namespace {

// Which triangles are usable on both surfaces, and the source's zero-area test of
// ClosestPointOnTriangle: the same for both arms, so once per call.
struct UsableTriangles {
  std::array<bool, kTrunkTriangleCount> usable, zeroArea;
};

UsableTriangles FindUsableTriangles(const ComputeTrunkClearance& stage) {
  const TriangleTests source = stage.sourceTriangleTests != nullptr
                                   ? *stage.sourceTriangleTests
                                   : ComputeTriangleTests(*stage.sourceSurface);
  const TriangleTests target = stage.targetTriangleTests != nullptr
                                   ? *stage.targetTriangleTests
                                   : ComputeTriangleTests(*stage.targetSurface);
  UsableTriangles triangles;
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    triangles.usable[e] = !source.degenerate[e] && !target.degenerate[e];
    triangles.zeroArea[e] = triangles.usable[e] && source.zeroArea[e];
  }
  return triangles;
}

// Distances of the source midpoint to every usable triangle (-1 for the others); returns the
// nearest triangle (-1 when none is usable) and its distance in `nearest`.
int NearestTriangle(const PosedSurface& source, const UsableTriangles& triangles,
                    const glm::vec3& midSource, std::array<float, kTrunkTriangleCount>* distance,
                    float* nearest) {
  int triangle = -1;
  *nearest = 3.4e38f;
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    const SurfaceTriangle& t = source.triangles[e];
    (*distance)[e] = -1.0f;
    if (!triangles.usable[e]) continue;
    const glm::vec3 x =
        triangles.zeroArea[e]
            ? ClosestPointOnTriangle(midSource, t.aWorld, t.bWorld, t.cWorld).point
            : ClosestPointOnProperTriangle(midSource, t.aWorld, t.bWorld, t.cWorld).point;
    (*distance)[e] = glm::length(midSource - x);
    if ((*distance)[e] < *nearest) {
      *nearest = (*distance)[e];
      triangle = e;
    }
  }
  return triangle;
}

// Soft-min blend of the planes of the nearest triangles (weights continuous in the pose, so the
// plane does not jump where the nearest triangle changes): the source signed distances of the
// midpoint and the elbow, and the target half-space sum (n_e . m - n_e . a_e), with the same
// weights (not yet divided by their sum).
struct BlendedPlanes {
  float weightSum = 0.0f, sourcePlaneDistance = 0.0f, sourceElbowPlaneDistance = 0.0f,
        targetOffset = 0.0f;
  glm::vec3 targetNormalSum{0.0f};
};

BlendedPlanes BlendTrunkPlanes(const ComputeTrunkClearance& stage,
                               const std::array<float, kTrunkTriangleCount>& distance,
                               float nearest, const glm::vec3& midSource,
                               const glm::vec3& elbowSource) {
  const float sigma = kTrunkPlaneBlend * stage.sourceHeight;
  constexpr float kCutoff = 6.0f;  // weights end at exp(-6), shifted to reach 0 continuously
  const float floorWeight = std::exp(-kCutoff);
  BlendedPlanes planes;
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    if (distance[e] < 0.0f) continue;
    const float u = (distance[e] - nearest) / sigma;
    if (!(u < kCutoff)) continue;
    const float w = std::exp(-u) - floorWeight;
    const SurfaceTriangle& ts = stage.sourceSurface->triangles[e];
    const SurfaceTriangle& tt = stage.targetSurface->triangles[e];
    planes.weightSum += w;
    planes.sourcePlaneDistance += w * glm::dot(ts.normalWorld, midSource - ts.aWorld);
    planes.sourceElbowPlaneDistance += w * glm::dot(ts.normalWorld, elbowSource - ts.aWorld);
    planes.targetNormalSum += w * tt.normalWorld;
    planes.targetOffset += w * glm::dot(tt.normalWorld, tt.aWorld);
  }
  return planes;
}

// The other forearm's (and hand's) gap to this arm, upper or lower segment: an arm the other
// hand rests on, or whose forearm the other crosses, keeps its egocentric placement, since
// moving it takes the contact away from under that hand or swaps the crossed forearms' order.
float OtherForearmGap(const PosedSurface& source, int arm) {
  const SurfaceCapsule& upperSource =
      source.capsules[Index(UpperSegment(static_cast<Limb>(arm)))];
  const SurfaceCapsule& otherForearm =
      source.capsules[Index(LowerSegment(static_cast<Limb>(1 - arm)))];
  const SurfaceCapsule& lowerSource = source.capsules[Index(LowerSegment(static_cast<Limb>(arm)))];
  const SegmentPair toUpper = ClosestPointsBetweenSegments(
      otherForearm.startWorld, otherForearm.endWorld, upperSource.startWorld, upperSource.endWorld);
  const SegmentPair toLower =
      ClosestPointsBetweenSegments(otherForearm.startWorld, otherForearm.endWorld,
                                   lowerSource.startWorld, lowerSource.endWorld);
  return std::min(glm::length(toUpper.pointFirst - toUpper.pointSecond) - upperSource.radius,
                  glm::length(toLower.pointFirst - toLower.pointSecond) - lowerSource.radius) -
         otherForearm.radius;
}

// Target: N . m >= offset + clearance with N the blended normal (divided by the weight sum); the
// midpoint's sphere outside, or no deeper than the source's depth scaled. The midpoint is
// (shoulder + elbow) / 2, and the bound relaxes with the weight to one no elbow can violate
// (n . shoulder - |upper arm|: the elbow is |upper arm| from the shoulder). The elbow's own sphere
// (the capsule's end cap) is bounded by the same plane the same way: the midpoint's bound alone
// let the outer half sink deeper than the source's (the child's upper arm across its chest,
// docs/choices.md "Trunk clearance").
void SetElbowBounds(const ComputeTrunkClearance& stage, const BlendedPlanes& planes,
                    float normalLength, const SurfaceCapsule& capTarget, float otherArmFade,
                    TrunkClearance* out) {
  const float heightRatio = stage.targetHeight / stage.sourceHeight;
  const glm::vec3 n = planes.targetNormalSum / normalLength;
  const float planeOffset = planes.targetOffset / planes.weightSum;
  const float toNormal = planes.weightSum / normalLength;
  const float clearance = capTarget.radius + std::min(0.0f, out->sourceGap * heightRatio);
  const float midpointBound = (planeOffset + clearance) * toNormal;
  const float elbowClearance = capTarget.radius + std::min(0.0f, out->sourceElbowGap * heightRatio);
  const float elbowSphereBound = (planeOffset + elbowClearance) * toNormal;
  const float shoulder = glm::dot(n, capTarget.startWorld);
  const float bound = std::max(2.0f * midpointBound - shoulder, elbowSphereBound);
  const float free = shoulder - capTarget.length;
  out->normalWorld = n;
  out->elbowBound = out->weight * bound + (1.0f - out->weight) * free;
  // The IK's preference bound is always exempt where the other forearm touches or crosses this
  // arm: turning that elbow's swivel out of the chest swapped the CMU folding arms' order.
  const float preferenceFade = stage.exemptArmsTheOtherForearmTouches ? 1.0f : otherArmFade;
  out->preferenceBound = preferenceFade * out->elbowBound + (1.0f - preferenceFade) * free;
  out->active = true;
}

}  // namespace

Status ComputeTrunkClearance::Run() const {
  assert(Validate().ok());
  const float activation = activationGap * sourceHeight;
  const UsableTriangles triangles = FindUsableTriangles(*this);
  for (int arm = 0; arm < 2; ++arm) {
    TrunkClearance& out = output->arms[arm];
    out = TrunkClearance();
    const LimbSegment upper = UpperSegment(static_cast<Limb>(arm));
    const SurfaceCapsule& capSource = sourceSurface->capsules[Index(upper)];
    const SurfaceCapsule& capTarget = targetSurface->capsules[Index(upper)];
    const glm::vec3 midSource = 0.5f * (capSource.startWorld + capSource.endWorld);
    std::array<float, kTrunkTriangleCount> distance;
    float nearest;
    out.triangle = NearestTriangle(*sourceSurface, triangles, midSource, &distance, &nearest);
    if (out.triangle < 0) continue;
    const BlendedPlanes planes =
        BlendTrunkPlanes(*this, distance, nearest, midSource, capSource.endWorld);
    const float normalLength = glm::length(planes.targetNormalSum);
    if (!(planes.weightSum > 0.0f) || !(normalLength > 1e-3f * planes.weightSum)) continue;
    out.sourceGap = planes.sourcePlaneDistance / planes.weightSum - capSource.radius;
    out.sourceElbowGap = planes.sourceElbowPlaneDistance / planes.weightSum - capSource.radius;
    const float otherArmGap = OtherForearmGap(*sourceSurface, arm);
    out.carriesOtherHand = otherArmGap < 0.5f * activation;
    // Full weight within half the activation gap, none beyond it (C1 in between), for both the
    // midpoint's own gap and the other forearm's.
    out.weight = 1.0f - Smoothstep(0.5f * activation, activation, std::fabs(out.sourceGap));
    const float otherArmFade = Smoothstep(0.5f * activation, activation, otherArmGap);
    if (exemptArmsTheOtherForearmTouches) out.weight *= otherArmFade;
    if (!(out.weight > 0.0f)) continue;
    SetElbowBounds(*this, planes, normalLength, capTarget, otherArmFade, &out);
  }
  return Status::Ok();
}

}  // namespace egomap
