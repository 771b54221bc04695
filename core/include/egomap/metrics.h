// Contact quality measured on the target against the source (METHOD.md section 8). Used by the
// tests, `egomap eval` and the demo's live readout. No allocation.
#pragma once
#include <array>
#include <memory>
#include <vector>

#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

struct ContactMetricsOptions {
  // A source joint touches an element when its distance to the element's surface is below this
  // share of the source height (the hand joint sits at the wrist: a palm on the belly puts it a
  // few centimetres off the skin, a hand over the mouth about a hand length: 13 cm on a 1.6 m
  // performer in rltonoli boca.bvh).
  float contactThreshold = 0.09f;
  // The gap of a hand / foot is its own extent's (the calibrations' effector shapes,
  // EffectorExtent toward the element's closest point) instead of the sphere closing the forearm /
  // shank capsule: what RetargetOptions::effectorExtent maps (docs/choices.md "Hands and feet on
  // the skin"). Where either side has no effector shape the sphere stands for it.
  bool effectorExtent = false;
};

struct FrameContactMetrics {
  // Per egocentric joint (egocentric_coordinates.h order).
  std::array<int, kEgocentricJointCount> element{};           // nearest valid element on the source
  std::array<float, kEgocentricJointCount> sourceDistance{};  // to it, metres
  std::array<float, kEgocentricJointCount> targetDistance{};  // target joint to the same element
  std::array<bool, kEgocentricJointCount> inContact{};
  // Gap between the joint's own limb surface and the element: the distance minus the limb radius
  // at the joint (EgocentricJointRadius; the hand is the sphere closing the forearm capsule, or
  // with ContactMetricsOptions::effectorExtent its own extent), on the source and the target. Negative when the limb sinks into the element.
  std::array<float, kEgocentricJointCount> sourceGap{};
  std::array<float, kEgocentricJointCount> targetGap{};
  // The contact error: |targetGap / targetHeight - sourceGap / sourceHeight| (0 when not in
  // contact): how far the limb's surface moved off (or into) the element, as a share of height.
  std::array<float, kEgocentricJointCount> contactError{};
  // The same with the joint centres: |targetDistance / targetHeight - sourceDistance /
  // sourceHeight|. It ignores limb thickness (a thick-armed child's wrist must stay further from
  // the body than the height ratio says); reported for comparison.
  std::array<float, kEgocentricJointCount> centreContactError{};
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

struct EgocentricPlanes;  // the source's planes (engine), for the order violations

// Measures retargeted frames: poses both characters' surfaces from local transforms, builds the
// source planes, and calls MeasureFrameContacts. Buffers are allocated once.
class FrameEvaluator {
 public:
  FrameEvaluator(const Character& source, const Character& target,
                 const ContactMetricsOptions& options = {});
  ~FrameEvaluator();
  Status Measure(Span<const Transform> sourceLocal, Span<const Transform> targetLocal,
                 FrameContactMetrics* out);
  // Poses and surfaces of the last measured frame.
  const HumanoidPose& sourcePose() const { return sourcePose_; }
  const HumanoidPose& targetPose() const { return targetPose_; }
  const PosedSurface& sourceSurface() const { return sourceSurface_; }
  const PosedSurface& targetSurface() const { return targetSurface_; }
  const std::vector<glm::mat4>& targetGlobal() const { return targetGlobal_; }

 private:
  const Character& source_;
  const Character& target_;
  ContactMetricsOptions options_;
  std::vector<glm::mat4> sourceGlobal_, targetGlobal_;
  HumanoidPose sourcePose_, targetPose_;
  PosedSurface sourceSurface_, targetSurface_;
  std::unique_ptr<EgocentricPlanes> planes_;  // allocated once
};

}  // namespace egomap
