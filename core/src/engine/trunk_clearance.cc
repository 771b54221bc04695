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

Status ComputeTrunkClearance::Run() const {
  assert(Validate().ok());
  const float heightRatio = targetHeight / sourceHeight;
  const float activation = activationGap * sourceHeight;
  const float sigma = kTrunkPlaneBlend * sourceHeight;
  constexpr float kCutoff = 6.0f;  // weights end at exp(-6), shifted to reach 0 continuously
  const float floorWeight = std::exp(-kCutoff);
  // Which triangles are usable on both surfaces, and the source's zero-area test of
  // ClosestPointOnTriangle: the same for both arms, so once per call.
  const TriangleTests source =
      sourceTriangleTests != nullptr ? *sourceTriangleTests : ComputeTriangleTests(*sourceSurface);
  const TriangleTests target =
      targetTriangleTests != nullptr ? *targetTriangleTests : ComputeTriangleTests(*targetSurface);
  std::array<bool, kTrunkTriangleCount> usable, zeroArea;
  for (int e = 0; e < kTrunkTriangleCount; ++e) {
    usable[e] = !source.degenerate[e] && !target.degenerate[e];
    zeroArea[e] = usable[e] && source.zeroArea[e];
  }
  for (int arm = 0; arm < 2; ++arm) {
    TrunkClearance& out = output->arms[arm];
    out = TrunkClearance();
    const LimbSegment upper = UpperSegment(static_cast<Limb>(arm));
    const SurfaceCapsule& capSource = sourceSurface->capsules[Index(upper)];
    const SurfaceCapsule& capTarget = targetSurface->capsules[Index(upper)];
    const glm::vec3 midSource = 0.5f * (capSource.startWorld + capSource.endWorld);
    // Distances of the source midpoint to every usable triangle, and the nearest.
    std::array<float, kTrunkTriangleCount> distance;
    float nearest = 3.4e38f;
    for (int e = 0; e < kTrunkTriangleCount; ++e) {
      const SurfaceTriangle& t = sourceSurface->triangles[e];
      distance[e] = -1.0f;
      if (!usable[e]) continue;
      const glm::vec3 x =
          zeroArea[e] ? ClosestPointOnTriangle(midSource, t.aWorld, t.bWorld, t.cWorld).point
                      : ClosestPointOnProperTriangle(midSource, t.aWorld, t.bWorld, t.cWorld).point;
      distance[e] = glm::length(midSource - x);
      if (distance[e] < nearest) {
        nearest = distance[e];
        out.triangle = e;
      }
    }
    if (out.triangle < 0) continue;
    // Soft-min blend of the planes of the nearest triangles (weights continuous in the pose, so
    // the plane does not jump where the nearest triangle changes): the source signed distance and
    // the target half-space sum (n_e . m - n_e . a_e) with the same weights.
    float weightSum = 0.0f, sourcePlaneDistance = 0.0f, sourceElbowPlaneDistance = 0.0f,
          targetOffset = 0.0f;
    glm::vec3 targetNormalSum(0.0f);
    for (int e = 0; e < kTrunkTriangleCount; ++e) {
      if (distance[e] < 0.0f) continue;
      const float u = (distance[e] - nearest) / sigma;
      if (!(u < kCutoff)) continue;
      const float w = std::exp(-u) - floorWeight;
      const SurfaceTriangle& ts = sourceSurface->triangles[e];
      const SurfaceTriangle& tt = targetSurface->triangles[e];
      weightSum += w;
      sourcePlaneDistance += w * glm::dot(ts.normalWorld, midSource - ts.aWorld);
      sourceElbowPlaneDistance += w * glm::dot(ts.normalWorld, capSource.endWorld - ts.aWorld);
      targetNormalSum += w * tt.normalWorld;
      targetOffset += w * glm::dot(tt.normalWorld, tt.aWorld);
    }
    const float normalLength = glm::length(targetNormalSum);
    if (!(weightSum > 0.0f) || !(normalLength > 1e-3f * weightSum)) continue;
    out.sourceGap = sourcePlaneDistance / weightSum - capSource.radius;
    out.sourceElbowGap = sourceElbowPlaneDistance / weightSum - capSource.radius;
    // The other forearm's (and hand's) gap to this arm, upper or lower segment: an arm the other
    // hand rests on, or whose forearm the other crosses, keeps its egocentric placement, since
    // moving it takes the contact away from under that hand or swaps the crossed forearms' order.
    const SurfaceCapsule& otherForearm =
        sourceSurface->capsules[Index(LowerSegment(static_cast<Limb>(1 - arm)))];
    const SurfaceCapsule& lowerSource =
        sourceSurface->capsules[Index(LowerSegment(static_cast<Limb>(arm)))];
    const SegmentPair toUpper = ClosestPointsBetweenSegments(
        otherForearm.startWorld, otherForearm.endWorld, capSource.startWorld, capSource.endWorld);
    const SegmentPair toLower =
        ClosestPointsBetweenSegments(otherForearm.startWorld, otherForearm.endWorld,
                                     lowerSource.startWorld, lowerSource.endWorld);
    const float otherArmGap =
        std::min(glm::length(toUpper.pointFirst - toUpper.pointSecond) - capSource.radius,
                 glm::length(toLower.pointFirst - toLower.pointSecond) - lowerSource.radius) -
        otherForearm.radius;
    out.carriesOtherHand = otherArmGap < 0.5f * activation;
    // Full weight within half the activation gap, none beyond it (C1 in between), for both the
    // midpoint's own gap and the other forearm's.
    out.weight = 1.0f - Smoothstep(0.5f * activation, activation, std::fabs(out.sourceGap));
    const float otherArmFade = Smoothstep(0.5f * activation, activation, otherArmGap);
    if (exemptArmsTheOtherForearmTouches) out.weight *= otherArmFade;
    if (!(out.weight > 0.0f)) continue;
    // Target: N . m >= offset + clearance with N the blended normal (divided by the weight sum);
    // the midpoint's sphere outside, or no deeper than the source's depth scaled. The midpoint is
    // (shoulder + elbow) / 2, and the bound relaxes with the weight to one no elbow can violate
    // (n . shoulder - |upper arm|: the elbow is |upper arm| from the shoulder).
    // The elbow's own sphere (the capsule's end cap) is bounded by the same plane the same way:
    // the midpoint's bound alone let the outer half sink deeper than the source's (the child's
    // upper arm across its chest, docs/choices.md "Trunk clearance").
    const glm::vec3 n = targetNormalSum / normalLength;
    const float planeOffset = targetOffset / weightSum;
    const float toNormal = weightSum / normalLength;
    const float clearance = capTarget.radius + std::min(0.0f, out.sourceGap * heightRatio);
    const float midpointBound = (planeOffset + clearance) * toNormal;
    const float elbowClearance =
        capTarget.radius + std::min(0.0f, out.sourceElbowGap * heightRatio);
    const float elbowSphereBound = (planeOffset + elbowClearance) * toNormal;
    const float shoulder = glm::dot(n, capTarget.startWorld);
    const float bound = std::max(2.0f * midpointBound - shoulder, elbowSphereBound);
    const float free = shoulder - capTarget.length;
    out.normalWorld = n;
    out.elbowBound = out.weight * bound + (1.0f - out.weight) * free;
    // The IK's preference bound is always exempt where the other forearm touches or crosses this
    // arm: turning that elbow's swivel out of the chest swapped the CMU folding arms' order.
    const float preferenceFade = exemptArmsTheOtherForearmTouches ? 1.0f : otherArmFade;
    out.preferenceBound = preferenceFade * out.elbowBound + (1.0f - preferenceFade) * free;
    out.active = true;
  }
  return Status::Ok();
}

}  // namespace egomap
