// The reach lean (docs/choices.md "Reach lean"): where a hand's egocentric target lies beyond
// its arm's reach (a long trunk with short arms reaching for the knees), the trunk turns forward
// about the hips until the shoulder is near enough. METHOD.md maps only the limbs; this extension
// is off in the paper's plain method.
#pragma once
#include "egomap/math.h"

namespace egomap {

struct ReachLeanArm {
  glm::vec3 shoulderWorld{0.0f};
  glm::vec3 handTargetWorld{0.0f};
  float reach = 0.0f;  // upper arm + forearm length
  // How far the source's own arm is extended this frame (|hand - shoulder| / reach): the target
  // may be as extended as that, so source = target never leans.
  float sourceExtension = 0.0f;
  // The share of the hand's target that stays where it is when the trunk turns: its importance on
  // the leg capsules. A target on the trunk or the other arm turns with the trunk, so leaning
  // toward it gains nothing; the arm's angle is scaled by this share.
  float legShare = 0.0f;
};

struct ReachLean {
  glm::vec3 pivotWorld{0.0f};          // the hips joint: the trunk turns about it
  glm::vec3 leftWorld{1.0f, 0.0f, 0.0f};  // the body's left (unit): a positive turn is forward
  ReachLeanArm arms[2];
  float maxAngle = 0.7854f;  // radians (45 degrees)

  // Per arm, the smallest forward turn in [0, maxAngle] that brings its hand target within
  // max(kLeanExtension, sourceExtension) x reach of its shoulder, or, where no turn does, the
  // smallest turn that comes closest, times the arm's legShare; the larger of the two arms'.
  // 0 when both are within reach. Continuous in its inputs.
  float Angle() const;
};

// The share of the reach a target may need before the trunk leans: the limb IK's soft reach band
// starts near full extension (docs/planes-and-ik.md).
constexpr float kLeanExtension = 0.97f;

}  // namespace egomap
