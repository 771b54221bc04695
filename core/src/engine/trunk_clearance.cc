// Trunk clearance of the upper arms (docs/choices.md "Trunk clearance").
#include "egomap/trunk_clearance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "egomap/egocentric_coordinates.h"
#include "egomap/geometry.h"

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
  EGOMAP_RETURN_IF_ERROR(Validate());
  const float heightRatio = targetHeight / sourceHeight;
  for (int arm = 0; arm < 2; ++arm) {
    TrunkClearance& out = output->arms[arm];
    out = TrunkClearance();
    const LimbSegment upper = UpperSegment(static_cast<Limb>(arm));
    const SurfaceCapsule& capSource = sourceSurface->capsules[Index(upper)];
    const SurfaceCapsule& capTarget = targetSurface->capsules[Index(upper)];
    const glm::vec3 midSource = 0.5f * (capSource.startWorld + capSource.endWorld);
    // The nearest non-degenerate trunk triangle of the source midpoint.
    float bestDistance = 3.4e38f;
    int best = -1;
    glm::vec3 bestPoint(0.0f);
    for (int e = 0; e < kTrunkTriangleCount; ++e) {
      const SurfaceTriangle& t = sourceSurface->triangles[e];
      if (IsDegenerateTriangle(t) || IsDegenerateTriangle(targetSurface->triangles[e])) continue;
      const glm::vec3 x = ClosestPointOnTriangle(midSource, t.aWorld, t.bWorld, t.cWorld).point;
      const float d = glm::length(midSource - x);
      if (d < bestDistance) {
        bestDistance = d;
        best = e;
        bestPoint = x;
      }
    }
    // An upper arm the other hand rests on keeps its egocentric placement: moving it out of the
    // chest would take the contact away from under that hand (arms folded across the chest).
    const SurfaceCapsule& otherForearm =
        sourceSurface->capsules[Index(LowerSegment(static_cast<Limb>(1 - arm)))];
    const float otherHandGap = SignedDistanceToCapsule(otherForearm.endWorld, capSource.startWorld,
                                                       capSource.endWorld, capSource.radius) -
                               otherForearm.radius;
    out.carriesOtherHand = otherHandGap < activationGap * sourceHeight;
    if (best < 0) continue;
    const SurfaceTriangle& triSource = sourceSurface->triangles[best];
    // Signed by the side of the triangle's plane the midpoint is on.
    const float side =
        glm::dot(triSource.normalWorld, midSource - bestPoint) >= 0.0f ? 1.0f : -1.0f;
    const float sourceGap = side * bestDistance - capSource.radius;
    out.triangle = best;
    out.sourceGap = sourceGap;
    // Far in front, or far behind (beside the mesh, or deep inside it), the plane says nothing.
    if (!(std::fabs(sourceGap) < activationGap * sourceHeight) || out.carriesOtherHand) continue;
    // Target: the midpoint's sphere outside the plane, or no deeper than the source's depth
    // scaled; midpoint = (shoulder + elbow) / 2 gives the elbow's bound.
    const SurfaceTriangle& triTarget = targetSurface->triangles[best];
    const glm::vec3 n = triTarget.normalWorld;
    const float clearance = capTarget.radius + std::min(0.0f, sourceGap * heightRatio);
    out.normalWorld = n;
    out.elbowBound =
        2.0f * (glm::dot(n, triTarget.aWorld) + clearance) - glm::dot(n, capTarget.startWorld);
    out.active = true;
  }
  return Status::Ok();
}

}  // namespace egomap
