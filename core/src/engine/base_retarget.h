// Base retarget (METHOD.md section 6): rotation transfer through the canonical frames, root
// translation scaled by the ratio of hip heights. On its own it is the baseline mode.
#pragma once
#include <vector>

#include "egomap/character.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

// Precomputed once per (source, target) pair.
struct BaseRetargetMap {
  // For every target joint: the canonical bone it carries (-1 = keeps its rest local transform).
  std::vector<int> targetJointBone;
  // For target joints outside the canonical set: the source joint with the same name (-1 = none).
  // Its rotation relative to its rest is copied (fingers, twist bones of one rig family).
  std::vector<int> targetJointSourceJoint;
  int targetHipsJoint = -1;
  int sourceHipsJoint = -1;
  glm::quat facingSourceToTarget{1, 0, 0, 0};  // yaw taking the source's forward to the target's
  float hipsHeightRatio = 1.0f;                // target hips height / source hips height
  // Target leg length / source leg length (thigh + shank, both legs): the stride's scale.
  float strideRatio = 1.0f;
};

Expected<BaseRetargetMap> BuildBaseRetargetMap(const Character& source, const Character& target);

// One frame. No allocation.
struct BaseRetarget {
  const Character* source = nullptr;
  const Character* target = nullptr;
  const BaseRetargetMap* map = nullptr;
  Span<const glm::mat4> sourceGlobalWorld;  // every source joint
  Span<Transform> targetLocalOut;           // every target joint
  Span<glm::mat4> targetGlobalWorldOut;     // every target joint
  // Horizontal root travel scaled by the stride ratio instead of the hips-height ratio, so the
  // root and the planted feet agree (docs/choices.md "Root motion"); the height stays scaled by
  // the hips. false: METHOD.md section 6 as written (the baseline).
  bool strideTravel = false;
  Status Validate() const;
  Status Run() const;
};

// Canonical rotation of a source bone carried into the target's facing: the rotation the target's
// canonical frame must have in world space.
inline glm::quat CarryCanonicalRotation(const BaseRetargetMap& map, const glm::quat& sourceCanonicalWorld) {
  return glm::normalize(map.facingSourceToTarget * sourceCanonicalWorld);
}

// Forward kinematics where some joints get a prescribed global rotation: for joint i with
// hasRotationWorld[i], its local rotation is solved from its parent's global; the others keep
// `local`. Translations/scales come from `local`. No allocation. `local` is updated in place.
void ForwardKinematicsWithGlobalRotations(const Skeleton& skeleton, Span<Transform> local,
                                          Span<const glm::quat> rotationWorld,
                                          Span<const unsigned char> hasRotationWorld,
                                          Span<glm::mat4> globalWorldOut);

}  // namespace egomap
