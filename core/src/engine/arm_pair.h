// Arm pair refinement (our extension of the method, docs/choices.md "Arm pair refinement"). The
// limb IK solves each arm alone, against targets denormalised on the other arm's capsules as the
// previous pass left them. Where the arms hold each other (folded arms: each hand on the other
// upper arm, the forearms crossed) on a thick-armed target, the two solutions disagree: a hand
// sinks into the upper arm that moved under it, the forearms sink into each other, the front
// upper arm into the chest. This stage moves the two arms' elbows and hands onto the pair's
// constraints together, a few rounds of projections (position-based, Jacobi: every correction of
// a round is computed from the same positions, so the left and right arms are treated alike),
// each round ending with the analytic two-bone placement that restores the bone lengths:
// - capsules of different arms sink into each other no deeper than on the source, scaled by the
//   height ratio;
// - the crossed forearms keep the source's front/back order (half its scaled separation);
// - a hand anchored to a capsule of the other arm (AnchorContacts) keeps the distance the anchor
//   gave it from that capsule's axis;
// - an elbow stays on its trunk clearance half-space (TrunkClearance::elbowBound);
// - hands that touch each other on the source (their skin extents within a centimetre or so) come
//   as near each other as the source's scaled gap, sliding over the element each hand is anchored
//   on rather than into it (the paper's mutual constraints between limbs, METHOD.md section 3:
//   the other arm's elements; the hand itself is no element, so the pair is kept here).
// Where nothing is violated nothing moves (each correction is a hinge, continuous in the pose).
// No allocation.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "egomap/status.h"
#include "engine/trunk_clearance.h"

namespace egomap {

constexpr int kMaxArmPairRounds = 16;

struct ArmChain {
  glm::vec3 shoulderWorld{0.0f};  // fixed
  glm::vec3 elbowWorld{0.0f};
  glm::vec3 handWorld{0.0f};
};

// A hand held at a distance from the axis of one capsule of the other arm.
struct HandAnchorOnArm {
  float weight = 0.0f;                               // 0: none; 1: the full correction each round
  LimbSegment segment = LimbSegment::kLeftUpperArm;  // a segment of the other arm (weight > 0)
  float axisDistance = 0.0f;                         // wanted |hand - axis|, metres
};

// A hand held at its distance from the target's trunk/head mesh (the nearest of its triangles)
// or from a leg capsule's axis (a to b).
struct HandAnchorOnElement {
  bool known = false;  // false: no element
  bool trunk = true;
  glm::vec3 aWorld{0.0f}, bWorld{0.0f};
  float distance = 0.0f;  // wanted |hand - closest point|, metres
};

// The two hands' own extents, for the gap between them (docs/choices.md "Hands that touch each
// other"). Shapes null or not calibrated: no hand pair.
struct HandPairInput {
  std::array<const EffectorShape*, 2> sourceShape{};  // leftHand, rightHand
  std::array<const EffectorShape*, 2> targetShape{};
  std::array<glm::vec3, 2> sourceHandWorld{glm::vec3(0.0f), glm::vec3(0.0f)};
  std::array<glm::quat, 2> sourceRotationWorld{glm::quat(1, 0, 0, 0), glm::quat(1, 0, 0, 0)};
  // The target hands' canonical rotations as the IK left them (the refinement moves the hand
  // joints, not their rotations).
  std::array<glm::quat, 2> targetRotationWorld{glm::quat(1, 0, 0, 0), glm::quat(1, 0, 0, 0)};
  // The element each hand's contact anchor chose (AnchorContacts), as the hand's target lay from
  // it: the pair's moves lose their component into it and the hand keeps that distance, both by
  // the anchor's weight, so hands meeting over a wider belly or head slide over it.
  std::array<HandAnchorOnElement, 2> anchors{};
  // The target's posed trunk/head mesh (it does not move in the refinement); needed when an
  // anchor is on the trunk.
  const PosedSurface* trunkSurface = nullptr;
};

struct RefineArmPair {
  // The target's arms after the limb IK (Limb::kLeftArm, Limb::kRightArm); the bone lengths are
  // taken from them.
  std::array<ArmChain, 2> arms;
  std::array<float, 2> upperRadius{};  // the target's capsule radii
  std::array<float, 2> lowerRadius{};
  // The source's posed surface: its arm capsules give the allowed depths and the forearm order.
  const PosedSurface* sourceSurface = nullptr;
  float heightRatio = 1.0f;  // target height / source height
  // The bodies' forward directions now (the Retargeter: each chest's canonical +Z), unit.
  glm::vec3 sourceForwardWorld{0.0f, 0.0f, 1.0f};
  glm::vec3 targetForwardWorld{0.0f, 0.0f, 1.0f};
  std::array<HandAnchorOnArm, 2> handAnchors;
  const TrunkClearances* clearances = nullptr;  // optional
  float sourceHeight = 0.0f;
  // The forearm order counts fully where the source forearms' gap is at most orderFullGap of the
  // source height, not from orderNoGap on (smoothstep between): apart, they have no order to
  // keep.
  float orderFullGap = 0.012f;
  float orderNoGap = 0.035f;
  // ... and fully once the source forearms are this share of the source height apart along the
  // forward direction, not at 0 (where the order's sign flips).
  float orderFadeIn = 0.01f;
  // Hands that touch each other: the pair counts fully where the source hands' gap is at most
  // handsFullGap of the source height, not from handsNoGap on (smoothstep between); a target gap
  // up to handsDeadBand of the target height beyond the scaled source gap is left as it is (so
  // source = target and a scaled target are untouched; the correction is a continuous hinge).
  HandPairInput hands;
  bool handPair = true;
  float handsFullGap = 0.005f;
  float handsNoGap = 0.04f;
  float handsDeadBand = 0.002f;
  int rounds = 2;  // 0 to kMaxArmPairRounds
  std::array<ArmChain, 2>* output = nullptr;

  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

}  // namespace egomap
