// Analytic two-bone limb IK (METHOD.md section 7, Appendix C): the standard solution (end joint
// first, swivel toward the mid target, restricted by the relaxed half-spaces of the egocentric
// planes), the reversed solution (mid joint first), and their blend by gamma in joint-angle
// space. No allocation. Choices are documented in docs/planes-and-ik.md.
#pragma once
#include "engine/egocentric_planes.h"
#include "egomap/math.h"
#include "egomap/status.h"

namespace egomap {

// Appendix C: gamma = max lambda_mid / (max lambda_end + max lambda_mid); 0 when both are 0.
float IkBlendGamma(float maxImportanceEnd, float maxImportanceMid);

// Fraction of the full reach (l1 + l2) over which the reach is softly clamped at each end of the
// reachable shell, so the limb never snaps straight (or fully folded) and does not pop.
constexpr float kIkSoftReachFraction = 0.01f;
// Targets this close (fraction of the reach) to the current joints keep the current limb, with a
// smooth blend to the analytic solution over the next band of the same width: source = target
// stays a fixed point where a straight limb would magnify float noise.
constexpr float kIkFixedPointFraction = 1e-5f;

// Swivel choice (docs/planes-and-ik.md "Choosing the swivel"):
// - a mid target closer to the root-end axis than this fraction of the mid circle's radius has
//   no reliable direction; the bend hint fades in below it, (1 - distance / (ratio R))^3 (fully
//   at the axis);
constexpr float kIkBendHintRatio = 0.25f;
// - the pull toward the preferred swivel, as a fraction of the mid circle's radius: the swivel
//   minimises the deepest violation plus pull * R * (1 - cos swivel);
constexpr float kIkSwivelPull = 0.1f;
// - the mid joint stays within this angle (radians) of the preferred direction, a constraint
//   traded against the half-spaces like any of them;
constexpr float kIkSwivelWindow = 1.5707963f;
// - the best swivels on either side of the preferred one are blended where their costs are
//   within this fraction of the circle radius.
constexpr float kIkSwivelTieBand = 0.02f;

struct LimbIkProblem {
  // Current (base) joint positions; the bone lengths are taken from them.
  glm::vec3 rootWorld{0.0f}, midWorld{0.0f}, endWorld{0.0f};
  // Current global rotations of the three bones (any consistent frame).
  glm::quat upperRotationWorld{1, 0, 0, 0}, lowerRotationWorld{1, 0, 0, 0},
      endRotationWorld{1, 0, 0, 0};
  glm::vec3 midTargetWorld{0.0f}, endTargetWorld{0.0f};
  float gamma = 0.0f;  // 0: standard solution, 1: reversed (IkBlendGamma)
  // Side the mid joint bends toward where the mid target gives no direction (a target near the
  // root-end axis): the retargeter passes knees forward, elbows back, in the upper bone's frame.
  // Its component across the axis weighs; longer than 1 counts as unit length; zero: no hint.
  glm::vec3 bendHintWorld{0.0f};
  glm::quat endTargetRotationWorld{1, 0, 0, 0};
  bool hasEndTargetRotation = false;
  // Half-space constraints (RelaxedPlane: n . (x - point) >= radius on the whole segment).
  const RelaxedPlane* upperPlanes[kPlanesPerSegment] = {};
  const RelaxedPlane* lowerPlanes[kPlanesPerSegment] = {};
  int upperPlaneCount = 0;
  int lowerPlaneCount = 0;
  float upperRadius = 0.0f;  // capsule radii of the two segments
  float lowerRadius = 0.0f;
  // A bound on the preferred swivel, n . mid >= bound (normal unit): where the mid target's own
  // swivel violates it, the preference turns to the nearest swivel meeting it (the circle's point
  // furthest along n when none does); the planes still restrict the result as usual. The
  // retargeter gives it the trunk clearance: moving the mid target alone left the elbow on its
  // circle up to 3 cm short of the bound (docs/choices.md "Trunk clearance").
  bool hasMidPreferenceBound = false;
  glm::vec3 midPreferenceNormal{0.0f, 1.0f, 0.0f};
  float midPreferenceBound = 0.0f;
};

struct LimbIkSolution {
  glm::vec3 midWorld{0.0f}, endWorld{0.0f};
  glm::quat upperRotationWorld{1, 0, 0, 0}, lowerRotationWorld{1, 0, 0, 0},
      endRotationWorld{1, 0, 0, 0};
  // Swivel of the standard solution's mid joint around the root-end axis, in radians, measured
  // from the preferred swivel (0 when the constraints allowed the preferred one), right-handed
  // about root -> end.
  float swivel = 0.0f;
  bool reachClamped = false;         // the standard end joint could not reach endTarget
  bool constraintsSatisfied = true;  // every plane (loosened as below) holds on the result
  // Planes the fixed joint (root for the upper segment, end for the lower) already violates:
  // loosened to pass through it (the other joint must do no worse than the fixed one).
  int loosenedPlaneCount = 0;
};

struct SolveLimbIk {
  const LimbIkProblem* problem = nullptr;
  LimbIkSolution* output = nullptr;
  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

}  // namespace egomap
