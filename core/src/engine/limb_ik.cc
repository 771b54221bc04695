// Analytic two-bone limb IK with swivel, half-space constraints and the Appendix C blend
// (METHOD.md section 7). Everything is closed form and allocation-free; all tolerances are
// relative to the limb's reach so the solver is scale invariant.
#include "engine/limb_ik.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

namespace egomap {
namespace {

constexpr int kMaxConstraints = 2 * kPlanesPerSegment;
// Sequential projection passes on the reversed solution's spheres (fixed cost, no iteration to
// convergence: docs/planes-and-ik.md).
constexpr int kProjectionPasses = 4;

// n . x >= bound, for x the point the constraint restricts (mid or end joint).
struct HalfSpace {
  glm::vec3 normal;
  float bound;
};

// Swivel constraint on the mid circle: slack(theta) = a cos(theta) + b sin(theta) - e >= 0.
struct SwivelArc {
  float a, b, e;
};

glm::vec3 AnyPerpendicular(const glm::vec3& axis) {
  const glm::vec3 helper = std::fabs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(axis, helper));
}

// Component of v orthogonal to the unit axis, normalised when longer than `tiny`.
bool PerpendicularDirection(const glm::vec3& v, const glm::vec3& axis, float tiny, glm::vec3* out) {
  const glm::vec3 w = v - axis * glm::dot(v, axis);
  const float len = glm::length(w);
  if (!(len > tiny)) return false;
  *out = w / len;
  return true;
}

glm::vec3 DirectionOr(const glm::vec3& v, float tiny, const glm::vec3& fallback) {
  const float len = glm::length(v);
  return len > tiny ? v / len : fallback;
}

glm::quat Slerp(const glm::quat& a, const glm::quat& b, float t) {
  return glm::normalize(glm::slerp(a, SameHemisphere(b, a), t));
}

// Reach with soft clamps at both ends of the shell (docs/planes-and-ik.md): identity inside, an
// exponential approach of the limit over the last `band` (C1 continuous), so the limb never snaps
// fully straight or folded and the elbow's speed stays bounded near full extension. The bands
// never start before the current extension, so the current pose is always a fixed point (source
// = target gives the motion back even for straight legs); a band narrower than `tiny` is a hard
// clamp. `shortOfMax` and `beyondMin` get reachMax - result and result - reachMin without the
// cancellation of those subtractions: deep in a band they are width * exp(-x), far below one ulp
// of the reach.
float SoftReach(float distance, float reachMin, float reachMax, float band, float current,
                float tiny, float* shortOfMax, float* beyondMin) {
  // Dead band of `tiny` around the current extension, shifted outside so it stays continuous:
  // target noise far below the solver's tolerance (float rounding of the denormalised targets,
  // ~1e-7 m) must not bend a straight limb, whose mid joint leaves the axis by sqrt(2 l change).
  const float change = distance - current;
  distance = std::fabs(change) <= tiny ? current : distance - std::copysign(tiny, change);
  const float hi = std::max(reachMax - band, current);
  const float lo = std::min(reachMin + band, current);
  if (distance > hi) {
    const float width = reachMax - hi;
    if (!(width > tiny)) {
      const float reached = std::min(distance, reachMax);
      *shortOfMax = reachMax - reached;
      *beyondMin = reached - reachMin;
      return reached;
    }
    const float remaining = std::exp(-(distance - hi) / width);
    const float reached = hi + width * (1.0f - remaining);
    *shortOfMax = width * remaining;
    *beyondMin = reached - reachMin;
    return reached;
  }
  if (distance < lo) {
    const float width = lo - reachMin;
    if (!(width > tiny)) {
      const float reached = std::max(distance, reachMin);
      *shortOfMax = reachMax - reached;
      *beyondMin = reached - reachMin;
      return reached;
    }
    const float remaining = std::exp(-(lo - distance) / width);
    const float reached = lo - width * (1.0f - remaining);
    *shortOfMax = reachMax - reached;
    *beyondMin = width * remaining;
    return reached;
  }
  *shortOfMax = reachMax - distance;
  *beyondMin = distance - reachMin;
  return distance;
}

// Keeps the preference's turn toward a bound Lipschitz in the bound where the preferred swivel
// is near the bound's peak (the share's denominator would vanish with phi): at most
// 1 / sqrt(2 k) times the bound's change over the circle's radius.
constexpr float kPreferenceStiffness = 0.1f;

float Slack(const SwivelArc& c, float theta) {
  return c.a * std::cos(theta) + c.b * std::sin(theta) - c.e;
}

float MinSlack(const SwivelArc* arcs, int count, float theta) {
  float m = 3.4e38f;
  for (int k = 0; k < count; ++k) m = std::min(m, Slack(arcs[k], theta));
  return m;
}

// Cost of the swivel (cos, sin) = (c, s) (docs/planes-and-ik.md "Choosing the swivel"), in
// metres: the deepest violation of the half-spaces plus a pull toward the preferred swivel,
// J = max(0, -min_k slack_k) + pull (1 - c). Both terms are continuous, so J is.
float SwivelCost(const SwivelArc* arcs, int count, float pull, float c, float s) {
  float deepest = 0.0f;
  for (int k = 0; k < count; ++k)
    deepest = std::min(deepest, arcs[k].a * c + arcs[k].b * s - arcs[k].e);
  return pull * (1.0f - c) - deepest;
}

// The two points where a cos + b sin = e (a sinusoid meets a level, or two cross), without trig
// beyond the square root: the angle of (a, b) plus or minus the atan2 form of acos(e / rho),
// well conditioned where the arc is nearly a point or the whole circle (native vs WebAssembly).
// False when they do not meet.
bool LevelPoints(float a, float b, float e, float tolerance, glm::vec2 out[2]) {
  const float rho = std::hypot(a, b);
  if (!(rho > tolerance) || std::fabs(e) > rho) return false;
  const float cp = a / rho, sp = b / rho;
  const float ch = e / rho, sh = std::sqrt(std::max(0.0f, (rho - e) * (rho + e))) / rho;
  out[0] = glm::vec2(cp * ch - sp * sh, sp * ch + cp * sh);
  out[1] = glm::vec2(cp * ch + sp * sh, sp * ch - cp * sh);
  return true;
}

// The swivel minimising J. J is the negated minimum of the sinusoids slack_k - pull (1 - c) and
// -pull (1 - c), so its minimum is at the peak of one of them or where two meet: the preferred
// swivel, the modified peaks, the arc ends (slack_k = 0) and the pairwise crossings (closed form,
// no iteration). The max(0, .) is an exact penalty: the minimum stays exactly on an arc end
// unless the half-space gains less slack per radian there than the pull costs, so a half-space
// the swivel barely moves is not chased around the circle. The best swivel is taken on each
// side of the preferred one (0 <= theta <= pi and -pi <= theta <= 0); within `band` metres of a
// tie between the sides they are blended by a smoothstep along the chord (the shorter way;
// singular only where they tie exactly and are opposite).
float ChooseSwivel(const SwivelArc* arcs, int count, float tolerance, float pull, float band) {
  if (count == 0 || MinSlack(arcs, count, 0.0f) >= -tolerance) return 0.0f;
  float costPlus = SwivelCost(arcs, count, pull, 1.0f, 0.0f), costMinus = costPlus;
  glm::vec2 plus(1.0f, 0.0f), minus(1.0f, 0.0f);
  // Strictly cheaper only: a tolerance preferring the swivel nearer 0 would step between it and
  // the minimum of a flat J (a millimetre at the elbow).
  auto consider = [&](const glm::vec2& p) {
    const float cost = SwivelCost(arcs, count, pull, p.x, p.y);
    if (p.y >= 0.0f && cost < costPlus) {
      costPlus = cost;
      plus = p;
    }
    if (p.y <= 0.0f && cost < costMinus) {
      costMinus = cost;
      minus = p;
    }
  };
  glm::vec2 points[2];
  for (int k = 0; k < count; ++k) {
    const SwivelArc& arc = arcs[k];
    const float peakNorm = std::hypot(arc.a + pull, arc.b);
    if (peakNorm > tolerance) consider(glm::vec2(arc.a + pull, arc.b) / peakNorm);
    if (LevelPoints(arc.a, arc.b, arc.e, tolerance, points)) {
      consider(points[0]);
      consider(points[1]);
    }
    for (int m = k + 1; m < count; ++m) {
      if (!LevelPoints(arc.a - arcs[m].a, arc.b - arcs[m].b, arc.e - arcs[m].e, tolerance, points))
        continue;
      consider(points[0]);
      consider(points[1]);
    }
  }
  // A side whose best is where the sides meet (0 or pi) has no minimum of its own: the other
  // side's best is the cheaper one, taken as it is (an arc end stays exact).
  if (plus.y == 0.0f) return std::atan2(minus.y, minus.x);
  if (minus.y == 0.0f) return std::atan2(plus.y, plus.x);
  // Weight of the positive side: 1 when it is cheaper by `band` or more, 1/2 at a tie.
  const float w = Smoothstep(-band, band, costMinus - costPlus);
  const glm::vec2 chosen = (1.0f - w) * minus + w * plus;
  return std::atan2(chosen.y, chosen.x);
}

// Moves the unit direction w, outside the cap n . w >= m, onto it by rotating it toward n
// (shortest move).
glm::vec3 ProjectOnCap(const glm::vec3& w, const glm::vec3& n, float m) {
  glm::vec3 tangent;
  if (!PerpendicularDirection(w, n, 1e-6f, &tangent)) tangent = AnyPerpendicular(n);
  return m * n + std::sqrt(std::max(0.0f, 1.0f - m * m)) * tangent;
}

// Direction from `centre` with length `radius`, pulled onto the caps of the half-spaces that the
// fixed centre itself satisfies (reversed solution, docs/planes-and-ik.md).
glm::vec3 ConstrainedDirection(glm::vec3 w, const glm::vec3& centre, float radius,
                               const HalfSpace* spaces, int count) {
  float minCosine[kPlanesPerSegment];
  for (int k = 0; k < count; ++k)
    minCosine[k] = (spaces[k].bound - glm::dot(spaces[k].normal, centre)) / radius;
  for (int pass = 0; pass < kProjectionPasses; ++pass) {
    bool moved = false;
    for (int k = 0; k < count; ++k) {
      const float m = minCosine[k];
      if (m > 1.0f) continue;  // out of reach on this sphere: nothing to gain
      if (glm::dot(spaces[k].normal, w) >= m) continue;
      w = ProjectOnCap(w, spaces[k].normal, m);
      moved = true;
    }
    // A pass that moved nothing leaves the same w to the next one, which would move nothing.
    if (!moved) break;
  }
  return w;
}

// A half-space the fixed joint of the segment already violates cannot be reached by moving the
// other joint: it is loosened to pass through the fixed joint ("no worse than the fixed joint").
// Unlike dropping it, this is continuous as the fixed joint crosses the plane.
HalfSpace LoosenedTo(const HalfSpace& h, const glm::vec3& fixedJoint) {
  return HalfSpace{h.normal, std::min(h.bound, glm::dot(h.normal, fixedJoint))};
}

HalfSpace ToHalfSpace(const RelaxedPlane& plane, float radius) {
  return HalfSpace{plane.normalWorld, glm::dot(plane.normalWorld, plane.pointWorld) + radius};
}

bool IsUnitQuat(const glm::quat& q) {
  return IsFinite(q) && std::fabs(glm::length(q) - 1.0f) < 1e-2f;
}

void AppendError(std::string* errors, const std::string& what) {
  if (!errors->empty()) errors->append("; ");
  errors->append(what);
}

}  // namespace

float IkBlendGamma(float maxImportanceEnd, float maxImportanceMid) {
  const float sum = maxImportanceEnd + maxImportanceMid;
  if (!(sum > 0.0f) || !std::isfinite(sum)) {
    // 0/0: nothing near either joint, the standard solution. inf: the infinite one wins.
    if (std::isinf(maxImportanceMid) && !std::isinf(maxImportanceEnd)) return 1.0f;
    if (std::isinf(maxImportanceMid) && std::isinf(maxImportanceEnd)) return 0.5f;
    return 0.0f;
  }
  return std::clamp(maxImportanceMid / sum, 0.0f, 1.0f);
}

Status SolveLimbIk::Validate() const {
  std::string errors;
  if (problem == nullptr) AppendError(&errors, "problem is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (problem != nullptr) {
    const LimbIkProblem& p = *problem;
    if (!IsFinite(p.rootWorld)) AppendError(&errors, "rootWorld is not finite");
    if (!IsFinite(p.midWorld)) AppendError(&errors, "midWorld is not finite");
    if (!IsFinite(p.endWorld)) AppendError(&errors, "endWorld is not finite");
    if (!IsFinite(p.midTargetWorld)) AppendError(&errors, "midTargetWorld is not finite");
    if (!IsFinite(p.endTargetWorld)) AppendError(&errors, "endTargetWorld is not finite");
    if (!IsFinite(p.bendHintWorld)) AppendError(&errors, "bendHintWorld is not finite");
    if (!IsUnitQuat(p.upperRotationWorld))
      AppendError(&errors, "upperRotationWorld is not a finite unit quaternion");
    if (!IsUnitQuat(p.lowerRotationWorld))
      AppendError(&errors, "lowerRotationWorld is not a finite unit quaternion");
    if (!IsUnitQuat(p.endRotationWorld))
      AppendError(&errors, "endRotationWorld is not a finite unit quaternion");
    if (p.hasEndTargetRotation && !IsUnitQuat(p.endTargetRotationWorld))
      AppendError(&errors, "endTargetRotationWorld is not a finite unit quaternion");
    if (!(p.gamma >= 0.0f && p.gamma <= 1.0f))
      AppendError(&errors, "gamma " + std::to_string(p.gamma) + " is outside [0, 1]");
    if (IsFinite(p.rootWorld) && IsFinite(p.midWorld) && IsFinite(p.endWorld)) {
      const float l1 = glm::length(p.midWorld - p.rootWorld);
      const float l2 = glm::length(p.endWorld - p.midWorld);
      const float reach = l1 + l2;
      if (!(l1 > 1e-6f * reach))
        AppendError(&errors, "ZeroLengthBone: the upper bone (root to mid) has length 0");
      if (!(l2 > 1e-6f * reach))
        AppendError(&errors, "ZeroLengthBone: the lower bone (mid to end) has length 0");
    }
    if (!(std::isfinite(p.upperRadius) && p.upperRadius >= 0.0f))
      AppendError(&errors, "upperRadius must be finite and >= 0");
    if (!(std::isfinite(p.lowerRadius) && p.lowerRadius >= 0.0f))
      AppendError(&errors, "lowerRadius must be finite and >= 0");
    if (p.hasMidPreferenceBound &&
        (!IsFinite(p.midPreferenceNormal) || !std::isfinite(p.midPreferenceBound) ||
         std::fabs(glm::length(p.midPreferenceNormal) - 1.0f) > 1e-3f))
      AppendError(&errors, "midPreferenceBound is not finite or has a non-unit normal");
    const int counts[2] = {p.upperPlaneCount, p.lowerPlaneCount};
    const RelaxedPlane* const* lists[2] = {p.upperPlanes, p.lowerPlanes};
    const char* names[2] = {"upperPlanes", "lowerPlanes"};
    for (int s = 0; s < 2; ++s) {
      if (counts[s] < 0 || counts[s] > kPlanesPerSegment) {
        AppendError(&errors, std::string(names[s]) + " count " + std::to_string(counts[s]) +
                                 " is outside [0, 6]");
        continue;
      }
      for (int k = 0; k < counts[s]; ++k) {
        // Built only on failure: Validate runs every frame and must not allocate (short strings
        // fit the small-string buffer in libstdc++ but not in Emscripten's libc++).
        auto where = [&] { return std::string(names[s]) + "[" + std::to_string(k) + "]"; };
        const RelaxedPlane* plane = lists[s][k];
        if (plane == nullptr) {
          AppendError(&errors, where() + " is null");
        } else if (!IsFinite(plane->pointWorld) || !IsFinite(plane->normalWorld)) {
          AppendError(&errors, where() + " is not finite");
        } else if (std::fabs(glm::length(plane->normalWorld) - 1.0f) > 1e-3f) {
          AppendError(&errors, where() + " has a non-unit normal");
        }
      }
    }
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("SolveLimbIk: " + errors);
}

namespace {

// The limb as it is: bone lengths, directions and rotations, the scale of every tolerance, and
// the planes as half-spaces.
struct LimbState {
  glm::vec3 root{0.0f};
  float l1 = 0.0f, l2 = 0.0f, reach = 0.0f;
  float tiny = 0.0f, tolerance = 0.0f;  // relative to the reach: the solver is scale invariant
  glm::vec3 upperDir0{0.0f}, lowerDir0{0.0f};
  glm::quat upper0{1, 0, 0, 0}, lower0{1, 0, 0, 0}, end0{1, 0, 0, 0};
  HalfSpace upperSpaces[kPlanesPerSegment];
  HalfSpace lowerSpaces[kPlanesPerSegment];
};

// The circle the mid joint can be on once the end is placed: centre on the root-end axis, and an
// orthonormal (u, v) across the axis with u the preferred swivel (theta = 0).
struct MidCircle {
  glm::vec3 axis{0.0f}, centre{0.0f}, u{0.0f}, v{0.0f};
  float radius = 0.0f;
};

// The standard solution (METHOD.md section 7): end joint first, then the swivel.
struct StandardSolution {
  float distance = 0.0f;  // |end target - root|
  float reached = 0.0f;   // the soft-clamped reach
  glm::vec3 endWorld{0.0f}, midWorld{0.0f};
  float swivel = 0.0f;
  MidCircle circle;
};

LimbState PrepareLimb(const LimbIkProblem& p) {
  LimbState limb;
  limb.root = p.rootWorld;
  limb.l1 = glm::length(p.midWorld - limb.root);
  limb.l2 = glm::length(p.endWorld - p.midWorld);
  limb.reach = limb.l1 + limb.l2;
  limb.tiny = 1e-6f * limb.reach;
  limb.tolerance = 1e-6f * limb.reach;
  limb.upperDir0 = (p.midWorld - limb.root) / limb.l1;
  limb.lowerDir0 = (p.endWorld - p.midWorld) / limb.l2;
  limb.upper0 = glm::normalize(p.upperRotationWorld);
  limb.lower0 = glm::normalize(p.lowerRotationWorld);
  limb.end0 = glm::normalize(p.endRotationWorld);
  for (int k = 0; k < p.upperPlaneCount; ++k)
    limb.upperSpaces[k] = ToHalfSpace(*p.upperPlanes[k], p.upperRadius);
  for (int k = 0; k < p.lowerPlaneCount; ++k)
    limb.lowerSpaces[k] = ToHalfSpace(*p.lowerPlanes[k], p.lowerRadius);
  return limb;
}

// The end on the root-target axis at the soft-clamped reach, and the mid circle's centre and
// radius.
void PlaceEndAndMidCircle(const LimbIkProblem& p, const LimbState& limb,
                          StandardSolution* standard) {
  const float tiny = limb.tiny, reach = limb.reach, l1 = limb.l1, l2 = limb.l2;
  const glm::vec3 root = limb.root;
  const glm::vec3 toTarget = p.endTargetWorld - root;
  const float distance = glm::length(toTarget);
  const glm::vec3 axis =
      DirectionOr(toTarget, tiny, DirectionOr(p.endWorld - root, tiny, limb.upperDir0));
  const float reachMin = std::fabs(l1 - l2);
  const float band = std::min(kIkSoftReachFraction * reach, 0.5f * (reach - reachMin));
  const float current = std::clamp(glm::length(p.endWorld - root), reachMin, reach);
  // (Equal bones fully folded onto the root: keep a tiny reach so the circle is defined.)
  float shortOfReach = 0.0f;
  float beyondReachMin = 0.0f;
  const float softReached =
      SoftReach(distance, reachMin, reach, band, current, tiny, &shortOfReach, &beyondReachMin);
  const float reached = std::max(softReached, tiny);
  if (reached != softReached) beyondReachMin = reached - reachMin;
  // Mid circle: centre on the root-end axis, radius from the law of cosines in Heron's product
  // form, (L - D)(L + D)(D - |l1 - l2|)(D + |l1 - l2|) / (2D)^2 with L - D and D - |l1 - l2| from
  // SoftReach: near full extension (or fully folded) l1^2 - along^2 would cancel to the last bits
  // of D (docs/planes-and-ik.md, the mid circle's rounding).
  const float along = (l1 * l1 - l2 * l2 + reached * reached) / (2.0f * reached);
  standard->distance = distance;
  standard->reached = reached;
  standard->endWorld = root + axis * reached;
  standard->circle.axis = axis;
  standard->circle.radius = std::sqrt(std::max(0.0f, shortOfReach * (reach + reached)) *
                                      std::max(0.0f, beyondReachMin * (reached + reachMin))) /
                            (2.0f * reached);
  standard->circle.centre = root + axis * along;
}

// The preferred swivel u: toward the mid target projected on the circle plane. A mid target near
// the axis (within kIkBendHintRatio of the circle radius) has an ill-defined direction, which
// float noise turned by up to pi between frames (standing legs bent by the IK): there the bend
// hint (knees forward, elbows back) is added, fading in continuously as the target nears the
// axis (docs/planes-and-ik.md "bend hint"). Else the current mid's swivel.
void PreferSwivel(const LimbIkProblem& p, const LimbState& limb, MidCircle* circle) {
  const float tiny = limb.tiny;
  const glm::vec3 axis = circle->axis, centre = circle->centre;
  const float circleRadius = circle->radius;
  const glm::vec3 targetOffset = p.midTargetWorld - centre;
  const glm::vec3 targetPerpendicular = targetOffset - axis * glm::dot(targetOffset, axis);
  // (A circle of radius ~0 has no swivel to choose: no hint, and no 0 / 0.)
  const float hintRadius = kIkBendHintRatio * circleRadius;
  const float nearAxis = hintRadius > tiny
                             ? std::max(0.0f, 1.0f - glm::length(targetPerpendicular) / hintRadius)
                             : 0.0f;
  const float hintWeight = nearAxis * nearAxis * nearAxis;
  const glm::vec3 hint = p.bendHintWorld / std::max(1.0f, glm::length(p.bendHintWorld));
  const glm::vec3 hintPerpendicular = hint - axis * glm::dot(hint, axis);
  const glm::vec3 preferred = targetPerpendicular + (hintWeight * circleRadius) * hintPerpendicular;
  glm::vec3 u;
  if (!PerpendicularDirection(preferred, axis, tiny, &u) &&
      !PerpendicularDirection(p.midWorld - centre, axis, tiny, &u) &&
      !PerpendicularDirection(limb.upper0 * glm::vec3(0, 0, 1), axis, 1e-3f, &u)) {
    u = AnyPerpendicular(axis);
  }
  circle->u = u;
  circle->v = glm::cross(axis, u);
}

// The bound on the preferred swivel, slack(theta) = a cos + b sin - e on the circle as for the
// planes: the preference turns to the arc end nearest it, or to the peak where the bound is out
// of the circle's reach (both continuous as the arc opens or vanishes).
void BoundPreferredSwivel(const LimbIkProblem& p, const LimbState& limb, MidCircle* circle) {
  if (!p.hasMidPreferenceBound) return;
  const float a = circle->radius * glm::dot(p.midPreferenceNormal, circle->u);
  const float b = circle->radius * glm::dot(p.midPreferenceNormal, circle->v);
  const float e = p.midPreferenceBound - glm::dot(p.midPreferenceNormal, circle->centre);
  const float rho = std::hypot(a, b);
  if (a - e < 0.0f && rho > limb.tolerance) {
    // Turn toward the peak phi by the violation's share of cos's rise from here to the peak:
    // linear in the bound, so no square-root gain where the bound nears the circle's reach (an
    // exact arc end there magnified the calibrations' 0.06 mm asymmetry to 1.4 mm); the bound
    // holds where |phi| <= pi/2 (cos is concave there), and the peak is reached when it must.
    const float phi = std::atan2(b, a);
    const float rise = rho - a;  // rho (1 - cos phi) >= 0
    const float share = std::min(1.0f, (e - a) / (rise + kPreferenceStiffness * rho));
    const float turn = phi * share;
    circle->u = std::cos(turn) * circle->u + std::sin(turn) * circle->v;
    circle->v = glm::cross(circle->axis, circle->u);
  }
}

// Half-spaces as arcs of the swivel, loosened to the fixed root (upper) or end (lower); those
// whose value does not depend on the swivel are left out (the swivel cannot change them). Returns
// the swivel ChooseSwivel picks among them.
float ConstrainSwivel(const LimbIkProblem& p, const LimbState& limb, const glm::vec3& endStandard,
                      const MidCircle& circle) {
  const float circleRadius = circle.radius;
  SwivelArc arcs[kMaxConstraints + 1];
  int arcCount = 0;
  auto addArc = [&](const HalfSpace& h) {
    const SwivelArc arc{circleRadius * glm::dot(h.normal, circle.u),
                        circleRadius * glm::dot(h.normal, circle.v),
                        h.bound - glm::dot(h.normal, circle.centre)};
    if (!(std::hypot(arc.a, arc.b) > limb.tolerance)) return;
    arcs[arcCount++] = arc;
  };
  for (int k = 0; k < p.upperPlaneCount; ++k) addArc(LoosenedTo(limb.upperSpaces[k], limb.root));
  for (int k = 0; k < p.lowerPlaneCount; ++k) addArc(LoosenedTo(limb.lowerSpaces[k], endStandard));
  // Swivel window (docs/planes-and-ik.md): the mid joint stays within kIkSwivelWindow of the
  // preferred direction, an arc like the others (so it is traded against them when they
  // conflict), never excluding the preferred swivel itself: the knee does not swing behind the
  // leg to gain a few millimetres on a plane the swivel barely moves.
  if (arcCount > 0)
    arcs[arcCount++] = SwivelArc{circleRadius, 0.0f, circleRadius * std::cos(kIkSwivelWindow)};
  return ChooseSwivel(arcs, arcCount, limb.tolerance, kIkSwivelPull * circleRadius,
                      kIkSwivelTieBand * circleRadius);
}

StandardSolution SolveStandard(const LimbIkProblem& p, const LimbState& limb) {
  StandardSolution standard;
  PlaceEndAndMidCircle(p, limb, &standard);
  PreferSwivel(p, limb, &standard.circle);
  BoundPreferredSwivel(p, limb, &standard.circle);
  const MidCircle& circle = standard.circle;
  standard.swivel = ConstrainSwivel(p, limb, standard.endWorld, circle);
  standard.midWorld =
      circle.centre +
      circle.radius * (std::cos(standard.swivel) * circle.u + std::sin(standard.swivel) * circle.v);
  return standard;
}

// The reversed solution: mid joint first on its sphere, then the lower bone aims the end. The
// mid's sphere around the root takes the upper planes (loosened to the root); the end's sphere
// around the new mid takes the lower planes (loosened to the mid). Returns the two bone
// directions.
void SolveReversed(const LimbIkProblem& p, const LimbState& limb, glm::vec3* upperDir,
                   glm::vec3* lowerDir) {
  const glm::vec3 root = limb.root;
  glm::vec3 upperDirReversed = DirectionOr(p.midTargetWorld - root, limb.tiny, limb.upperDir0);
  {
    HalfSpace spaces[kPlanesPerSegment];
    for (int k = 0; k < p.upperPlaneCount; ++k) spaces[k] = LoosenedTo(limb.upperSpaces[k], root);
    upperDirReversed =
        ConstrainedDirection(upperDirReversed, root, limb.l1, spaces, p.upperPlaneCount);
  }
  const glm::vec3 midReversed = root + limb.l1 * upperDirReversed;
  glm::vec3 lowerDirReversed =
      DirectionOr(p.endTargetWorld - midReversed, limb.tiny, limb.lowerDir0);
  {
    HalfSpace spaces[kPlanesPerSegment];
    for (int k = 0; k < p.lowerPlaneCount; ++k)
      spaces[k] = LoosenedTo(limb.lowerSpaces[k], midReversed);
    lowerDirReversed =
        ConstrainedDirection(lowerDirReversed, midReversed, limb.l2, spaces, p.lowerPlaneCount);
  }
  *upperDir = upperDirReversed;
  *lowerDir = lowerDirReversed;
}

// Blend in joint-angle space (Appendix C): bone rotations = minimal rotation of the bone
// direction times the current rotation (twist kept); the upper slerped globally, the lower
// slerped local to the upper.
void BlendSolutions(const LimbIkProblem& p, const LimbState& limb,
                    const StandardSolution& standard, const glm::vec3& upperDirReversed,
                    const glm::vec3& lowerDirReversed, glm::quat* upperBlend,
                    glm::quat* lowerBlend) {
  const glm::vec3 upperDir0 = limb.upperDir0, lowerDir0 = limb.lowerDir0;
  const glm::quat upper0 = limb.upper0, lower0 = limb.lower0;
  const glm::quat upperStandard = glm::normalize(
      RotationBetween(upperDir0, (standard.midWorld - limb.root) / limb.l1) * upper0);
  const glm::quat lowerStandard = glm::normalize(
      RotationBetween(lowerDir0,
                      DirectionOr(standard.endWorld - standard.midWorld, limb.tiny, lowerDir0)) *
      lower0);
  const glm::quat upperReversed =
      glm::normalize(RotationBetween(upperDir0, upperDirReversed) * upper0);
  const glm::quat lowerReversed =
      glm::normalize(RotationBetween(lowerDir0, lowerDirReversed) * lower0);

  const float gamma = p.gamma;
  *upperBlend = Slerp(upperStandard, upperReversed, gamma);
  const glm::quat lowerLocalBlend = Slerp(glm::conjugate(upperStandard) * lowerStandard,
                                          glm::conjugate(upperReversed) * lowerReversed, gamma);
  *lowerBlend = glm::normalize(*upperBlend * lowerLocalBlend);
  // Fixed-point zone (docs/planes-and-ik.md): targets within kIkFixedPointFraction of the reach
  // of the current joints are float noise of the current pose (source = target); near full
  // extension the analytic solution magnifies that noise, so keep the current limb, blending
  // smoothly (C1) to the solution over the next band of the same width.
  const float fixedPoint = kIkFixedPointFraction * limb.reach;
  const float deviation = std::max(glm::length(p.endTargetWorld - p.endWorld),
                                   glm::length(p.midTargetWorld - p.midWorld));
  if (deviation < 2.0f * fixedPoint) {
    const float x = std::clamp(deviation / fixedPoint - 1.0f, 0.0f, 1.0f);
    const float w = x * x * (3.0f - 2.0f * x);
    *upperBlend = Slerp(upper0, *upperBlend, w);
    *lowerBlend = Slerp(lower0, *lowerBlend, w);
  }
}

// Which planes the result satisfies, each loosened to the segment's fixed joint (root for the
// upper segment, the final end for the lower one); loosened planes are counted.
void CheckPlanes(const LimbIkProblem& p, const LimbState& limb, const glm::vec3& mid,
                 const glm::vec3& end, LimbIkSolution* out) {
  bool satisfied = true;
  int loosened = 0;
  const float check = 1e-4f * limb.reach;
  for (int k = 0; k < p.upperPlaneCount + p.lowerPlaneCount; ++k) {
    const bool upper = k < p.upperPlaneCount;
    const HalfSpace& h = upper ? limb.upperSpaces[k] : limb.lowerSpaces[k - p.upperPlaneCount];
    const HalfSpace l = LoosenedTo(h, upper ? limb.root : end);
    if (l.bound < h.bound - limb.tolerance) ++loosened;
    if (glm::dot(h.normal, mid) < l.bound - check) satisfied = false;
  }
  out->constraintsSatisfied = satisfied;
  out->loosenedPlaneCount = loosened;
}

}  // namespace

Status SolveLimbIk::Run() const {
  assert(Validate().ok());
  const LimbIkProblem& p = *problem;
  const LimbState limb = PrepareLimb(p);
  const StandardSolution standard = SolveStandard(p, limb);
  glm::vec3 upperDirReversed, lowerDirReversed;
  SolveReversed(p, limb, &upperDirReversed, &lowerDirReversed);
  glm::quat upperBlend, lowerBlend;
  BlendSolutions(p, limb, standard, upperDirReversed, lowerDirReversed, &upperBlend, &lowerBlend);
  // Positions follow from the blended rotations and the bone lengths.
  const glm::vec3 upperDirLocal = glm::conjugate(limb.upper0) * limb.upperDir0;
  const glm::vec3 lowerDirLocal = glm::conjugate(limb.lower0) * limb.lowerDir0;
  const glm::vec3 mid = limb.root + limb.l1 * glm::normalize(upperBlend * upperDirLocal);
  const glm::vec3 end = mid + limb.l2 * glm::normalize(lowerBlend * lowerDirLocal);

  LimbIkSolution& out = *output;
  out.midWorld = mid;
  out.endWorld = end;
  out.upperRotationWorld = upperBlend;
  out.lowerRotationWorld = lowerBlend;
  // End orientation: the egocentric target when given, else kept relative to its parent.
  out.endRotationWorld = p.hasEndTargetRotation
                             ? glm::normalize(p.endTargetRotationWorld)
                             : glm::normalize(lowerBlend * glm::conjugate(limb.lower0) * limb.end0);
  out.swivel = standard.swivel;
  out.reachClamped = std::fabs(standard.reached - standard.distance) > limb.tiny;
  CheckPlanes(p, limb, mid, end, &out);
  return Status::Ok();
}

}  // namespace egomap
