// Contact quality measured on the target against the source (METHOD.md section 8). Used by the
// tests, `egomap eval` and the demo's live readout. No allocation.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "egomap/egocentric_coordinates.h"
#include "egomap/egocentric_planes.h"

namespace egomap {

struct ContactMetricsOptions {
  // A source joint touches an element when its distance to the element's surface is below this
  // share of the source height (the hand joint sits at the wrist: a palm on the belly puts it a
  // few centimetres off the skin).
  float contactThreshold = 0.04f;
};

// Distance of a point to a surface element's surface: unsigned to a triangle, |p - c| - r to a
// capsule (negative inside).
float DistanceToElement(const glm::vec3& pointWorld, const PosedSurface& surface, int element);

struct FrameContactMetrics {
  // Per egocentric joint (egocentric_coordinates.h order).
  std::array<int, kEgocentricJointCount> element{};           // nearest valid element on the source
  std::array<float, kEgocentricJointCount> sourceDistance{};  // to it, metres
  std::array<float, kEgocentricJointCount> targetDistance{};  // target joint to the same element
  std::array<bool, kEgocentricJointCount> inContact{};
  // |targetDistance / targetHeight - sourceDistance / sourceHeight| (0 when not in contact).
  std::array<float, kEgocentricJointCount> contactError{};
  float maxContactError = 0.0f;
  int contactCount = 0;
  // Depth of the forearm and shank capsules (and the outer half of upper arms and thighs) into the
  // trunk/head mesh, and between capsules of different limbs, on the target (metres), minus the
  // same depth on the source scaled by the height ratio (what the retargeting added), floored at 0.
  float trunkPenetration = 0.0f;
  float capsulePenetration = 0.0f;
  // Pairs (i, j) whose target segment i lies wholly behind the source plane ep_{i|j} denormalised
  // on the target (METHOD.md section 5), counted over the 48 planes.
  int orderViolations = 0;
};

// Measures one frame. `sourcePlanes` may be null (then orderViolations = 0).
void MeasureFrameContacts(const HumanoidPose& sourcePose, const PosedSurface& sourceSurface,
                          float sourceHeight, const HumanoidPose& targetPose,
                          const PosedSurface& targetSurface, float targetHeight,
                          const EgocentricPlanes* sourcePlanes,
                          const ContactMetricsOptions& options, FrameContactMetrics* out);

}  // namespace egomap
