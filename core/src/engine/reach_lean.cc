// The reach lean: a 1-D search over the forward turn of the trunk (docs/choices.md "Reach lean").
#include "engine/reach_lean.h"

#include <algorithm>
#include <cmath>

namespace egomap {
namespace {

// How far beyond its allowed distance the arm's target is with the trunk turned by `angle`
// (<= 0: within).
float Shortfall(const ReachLean& lean, const ReachLeanArm& arm, float angle, float allowed) {
  const glm::quat turn = glm::angleAxis(angle, lean.leftWorld);
  const glm::vec3 shoulder = lean.pivotWorld + turn * (arm.shoulderWorld - lean.pivotWorld);
  return glm::length(arm.handTargetWorld - shoulder) - allowed;
}

float SmallestAngle(const ReachLean& lean, const ReachLeanArm& arm, float allowed);

// The arm's angle: none within its allowed distance, else the smallest turn scaled by how far the
// hand falls short of the full reach upright.
float ArmAngle(const ReachLean& lean, const ReachLeanArm& arm) {
  if (!(arm.reach > 0.0f) || !(arm.legShare > 0.0f)) return 0.0f;
  float allowed = std::max(arm.allowedExtension, arm.sourceExtension) * arm.reach;
  if (Shortfall(lean, arm, 0.0f, allowed * (1.0f + 1e-5f)) <= 0.0f) return 0.0f;
  // Only as much as the hand falls short of the full reach upright (reach_lean.h).
  const float need = Smoothstep(kLeanBeyondFrom, kLeanBeyondFull,
                                Shortfall(lean, arm, 0.0f, arm.reach) / arm.reach);
  if (!(need > 0.0f)) return 0.0f;
  return need * SmallestAngle(lean, arm, allowed);
}

// The first turn within `allowed`, or, where none is, the first that reaches the closest distance
// any turn gives (so the angle grows continuously as the target comes within reach).
float SmallestAngle(const ReachLean& lean, const ReachLeanArm& arm, float allowed) {
  constexpr int kSteps = 24;
  float closest = Shortfall(lean, arm, 0.0f, 0.0f);
  for (int k = 1; k <= kSteps; ++k)
    closest = std::min(closest, Shortfall(lean, arm, lean.maxAngle * k / kSteps, 0.0f));
  allowed = std::max(allowed, closest);
  float below = 0.0f;
  for (int k = 1; k <= kSteps; ++k) {
    const float angle = lean.maxAngle * k / kSteps;
    if (Shortfall(lean, arm, angle, allowed) > 0.0f) {
      below = angle;
      continue;
    }
    float above = angle;  // within; the boundary lies in (below, above]
    for (int i = 0; i < 20; ++i) {
      const float mid = 0.5f * (below + above);
      (Shortfall(lean, arm, mid, allowed) > 0.0f ? below : above) = mid;
    }
    return above;
  }
  return 0.0f;  // no turn comes closer than none
}

}  // namespace

float ReachLean::Angle() const {
  return std::max(arms[0].legShare * ArmAngle(*this, arms[0]),
                  arms[1].legShare * ArmAngle(*this, arms[1]));
}

float StepReachLean(float wanted, float frameSeconds, ReachLeanState* state,
                    float radiansPerSecond) {
  if (!std::isfinite(wanted)) wanted = 0.0f;
  if (!state->have) {
    state->angle = wanted;
    state->have = true;
    return wanted;
  }
  const float step = frameSeconds * radiansPerSecond;
  state->angle += std::max(-step, std::min(step, wanted - state->angle));
  return state->angle;
}

}  // namespace egomap
