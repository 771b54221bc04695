// Contact anchoring of the end joints (docs/choices.md "Contact anchoring").
#include "engine/contact_anchor.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace egomap {
namespace {

void AppendError(std::string* errors, const std::string& message) {
  if (!errors->empty()) *errors += "; ";
  *errors += message;
}

// Closest point of a capsule's axis to x.
glm::vec3 AxisPoint(const SurfaceCapsule& capsule, const glm::vec3& x) {
  const glm::vec3 axis = capsule.endWorld - capsule.startWorld;
  const float length2 = glm::dot(axis, axis);
  if (!(length2 > 0.0f)) return capsule.startWorld;
  const float t = std::clamp(glm::dot(x - capsule.startWorld, axis) / length2, 0.0f, 1.0f);
  return capsule.startWorld + t * axis;
}

// The shift that gives `position` the candidate's distance to element e, along the element's
// normal at `position`: the plane's normal for a triangle (signed distances, so a target behind
// the plane comes back out), the radial direction for a capsule.
glm::vec3 NormalShift(const PosedSurface& surface, int element, const glm::vec3& position,
                      const glm::vec3& candidate) {
  if (element < kTrunkTriangleCount) {
    const SurfaceTriangle& t = surface.triangles[element];
    const float want = glm::dot(t.normalWorld, candidate - t.aWorld);
    const float have = glm::dot(t.normalWorld, position - t.aWorld);
    return (want - have) * t.normalWorld;
  }
  const SurfaceCapsule& c = surface.capsules[element - kTrunkTriangleCount];
  const glm::vec3 radial = position - AxisPoint(c, position);
  const float have = glm::length(radial);
  // On the axis the radial direction is undefined; such a target is deep inside the other limb,
  // which the planes and the other elements' shifts handle.
  if (!(have > 1e-6f * (c.length + c.radius))) return glm::vec3(0.0f);
  const float want = glm::length(candidate - AxisPoint(c, candidate));
  return ((want - have) / have) * radial;
}

}  // namespace

Status AnchorContacts::Validate() const {
  std::string errors;
  if (coordinates == nullptr) AppendError(&errors, "coordinates is null");
  if (targetSurface == nullptr) AppendError(&errors, "targetSurface is null");
  if (targets == nullptr) AppendError(&errors, "targets is null");
  if (!(std::isfinite(sourceHeight) && sourceHeight > 0.0f))
    AppendError(&errors, "sourceHeight must be positive and finite");
  if (!(std::isfinite(fullAnchorGap) && fullAnchorGap >= 0.0f))
    AppendError(&errors, "fullAnchorGap must be finite and >= 0");
  if (!(std::isfinite(noAnchorGap) && noAnchorGap > fullAnchorGap))
    AppendError(&errors, "noAnchorGap must be finite and greater than fullAnchorGap");
  if (!(std::isfinite(blendWidth) && blendWidth > 0.0f))
    AppendError(&errors, "blendWidth must be positive and finite");
  if (sourceJointRadius != nullptr) {
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const float r = (*sourceJointRadius)[j];
      if (!(std::isfinite(r) && r >= 0.0f))
        AppendError(&errors, "sourceJointRadius[" + std::to_string(j) + "] must be finite, >= 0");
    }
  }
  if (targetSurface != nullptr)
    egocentric_internal::ValidateSurface(*targetSurface, "targetSurface", &errors);
  if (targets != nullptr) {
    for (int j = 0; j < kEgocentricJointCount; ++j)
      if (!IsFinite(targets->positionWorld[j]))
        AppendError(&errors, "targets->positionWorld[" + std::to_string(j) + "] is not finite");
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("AnchorContacts: " + errors);
}

Status AnchorContacts::Run() const {
  assert(Validate().ok());
  const float full = fullAnchorGap * sourceHeight;
  const float none = noAnchorGap * sourceHeight;
  const float width = blendWidth * sourceHeight;
  constexpr float kCutoff = 6.0f;  // weights end at exp(-6), shifted to reach 0 continuously
  const float floorWeight = std::exp(-kCutoff);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    ContactAnchor anchor;
    if (midJoints || IsEndJoint(j)) {
      // Source gaps of the entries the denormalisation used (lambda-hat > 0).
      const float radius = sourceJointRadius != nullptr ? (*sourceJointRadius)[j] : 0.0f;
      std::array<float, kSurfaceElementCount> gap;
      float nearest = 3.4e38f;
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        gap[e] = 3.4e38f;
        if (!(targets->normalizedImportance[j][e] > 0.0f)) continue;
        const EgocentricCoordinateDebug& debug = coordinates->debug[j][e];
        // The extent is a support function: toward an element the fingers point past it reads
        // the plane through the fingertip, a gap of -10 cm to a triangle the hand does not touch,
        // which would win the soft minimum; capped at the limb radius it keeps only the thinner
        // sides, the palm's (docs/choices.md "Effector extent in the anchor").
        const float extent = entryLimbExtent && sourceJointRadius != nullptr
                                 ? std::min(debug.limbExtent, radius)
                                 : radius;
        gap[e] = glm::length(debug.displacementWorld) - extent;
        if (gap[e] < nearest) {
          nearest = gap[e];
          anchor.element = e;
        }
      }
      if (anchor.element >= 0 && nearest < none) {
        anchor.weight = 1.0f - Smoothstep(full, none, nearest);
        const glm::vec3 position = targets->positionWorld[j];
        glm::vec3 shiftSum(0.0f);
        float weightSum = 0.0f;
        for (int e = 0; e < kSurfaceElementCount; ++e) {
          const float u = (gap[e] - nearest) / width;
          if (!(u < kCutoff)) continue;
          const float w = std::exp(-u) - floorWeight;
          shiftSum +=
              w * NormalShift(*targetSurface, e, position, targets->candidatePositionWorld[j][e]);
          weightSum += w;
        }
        if (weightSum > 0.0f) {
          anchor.shiftWorld = (anchor.weight / weightSum) * shiftSum;
          targets->positionWorld[j] = position + anchor.shiftWorld;
        }
      }
    }
    if (output != nullptr) output->joints[j] = anchor;
  }
  return Status::Ok();
}

}  // namespace egomap
