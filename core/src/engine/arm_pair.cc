// Arm pair refinement (docs/choices.md "Arm pair refinement").
#include "engine/arm_pair.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "engine/geometry.h"
#include "egomap/math.h"

namespace egomap {
namespace {

void AppendError(std::string* errors, const std::string& message) {
  if (!errors->empty()) *errors += "; ";
  *errors += message;
}

bool IsArmSegment(LimbSegment s) {
  return LimbOf(s) == Limb::kLeftArm || LimbOf(s) == Limb::kRightArm;
}

// Corrections of one round (Jacobi: summed, applied together).
struct Corrections {
  std::array<glm::vec3, 2> elbow{glm::vec3(0.0f), glm::vec3(0.0f)};
  std::array<glm::vec3, 2> hand{glm::vec3(0.0f), glm::vec3(0.0f)};
};

// Moves the point at parameter t of an arm segment by delta, shared between the segment's moving
// joints as position-based projections do (the shoulder is fixed): for the forearm the elbow takes
// (1 - t) / ((1 - t)^2 + t^2) of it and the hand t / (...); for the upper arm the elbow takes
// 1 / t, capped at 2 (a point near the shoulder cannot be moved by the elbow alone).
void MoveSegmentPoint(int arm, bool lower, float t, const glm::vec3& delta, Corrections* c) {
  if (lower) {
    const float w = (1.0f - t) * (1.0f - t) + t * t;
    c->elbow[arm] += ((1.0f - t) / w) * delta;
    c->hand[arm] += (t / w) * delta;
  } else {
    c->elbow[arm] += (t / std::max(t * t, 0.25f)) * delta;
  }
}

// The analytic two-bone placement: the hand clamped into the reachable shell along the shoulder's
// direction to it, the elbow on its circle where the wanted elbow projects.
void PlaceArm(float l1, float l2, const glm::vec3& handWanted, const glm::vec3& elbowWanted,
              ArmChain* arm) {
  const glm::vec3 s = arm->shoulderWorld;
  const float reach = l1 + l2;
  const float tiny = 1e-6f * reach;
  glm::vec3 axis = handWanted - s;
  float distance = glm::length(axis);
  if (distance > tiny) {
    axis /= distance;
  } else {
    axis = glm::normalize(arm->handWorld - s);
  }
  distance = std::clamp(distance, std::fabs(l1 - l2) + tiny, reach - tiny);
  const float along = (l1 * l1 - l2 * l2 + distance * distance) / (2.0f * distance);
  const float radius = std::sqrt(std::max(0.0f, (l1 - along) * (l1 + along)));
  const glm::vec3 centre = s + along * axis;
  glm::vec3 w = elbowWanted - centre;
  w -= axis * glm::dot(w, axis);
  float len = glm::length(w);
  if (!(len > tiny)) {
    w = arm->elbowWorld - centre;
    w -= axis * glm::dot(w, axis);
    len = glm::length(w);
  }
  arm->handWorld = s + distance * axis;
  if (len > tiny) arm->elbowWorld = centre + (radius / len) * w;
}

// PlaceArm as a move: the arm moves by the placement of the wanted points minus the placement of
// its own, so no correction leaves it exactly where it is. Near full extension the placement alone
// is not the identity: the reach clamp (1e-6 of the reach) bends a straight arm by a few tenths
// of a millimetre, which a float-noise correction then switched on (source = target, 2e-5 m).
void MoveArm(float l1, float l2, const glm::vec3& handWanted, const glm::vec3& elbowWanted,
             ArmChain* arm) {
  ArmChain placedNow = *arm, placedWanted = *arm;
  PlaceArm(l1, l2, arm->handWorld, arm->elbowWorld, &placedNow);
  PlaceArm(l1, l2, handWanted, elbowWanted, &placedWanted);
  arm->handWorld += placedWanted.handWorld - placedNow.handWorld;
  arm->elbowWorld += placedWanted.elbowWorld - placedNow.elbowWorld;
}

}  // namespace

Status RefineArmPair::Validate() const {
  std::string errors;
  if (sourceSurface == nullptr) AppendError(&errors, "sourceSurface is null");
  if (output == nullptr) AppendError(&errors, "output is null");
  if (!(std::isfinite(heightRatio) && heightRatio > 0.0f))
    AppendError(&errors, "heightRatio must be positive and finite");
  if (!(std::isfinite(sourceHeight) && sourceHeight > 0.0f))
    AppendError(&errors, "sourceHeight must be positive and finite");
  if (!(std::isfinite(orderFullGap) && std::isfinite(orderNoGap) && orderFullGap >= 0.0f &&
        orderNoGap > orderFullGap))
    AppendError(&errors, "orderFullGap and orderNoGap must be finite with 0 <= full < no");
  if (!(std::isfinite(orderFadeIn) && orderFadeIn > 0.0f))
    AppendError(&errors, "orderFadeIn must be positive and finite");
  if (!(std::isfinite(handsFullGap) && std::isfinite(handsNoGap) && handsFullGap >= 0.0f &&
        handsNoGap > handsFullGap))
    AppendError(&errors, "handsFullGap and handsNoGap must be finite with 0 <= full < no");
  if (!(std::isfinite(handsDeadBand) && handsDeadBand >= 0.0f))
    AppendError(&errors, "handsDeadBand must be finite and >= 0");
  for (int k = 0; k < 2; ++k) {
    if (!IsFinite(hands.sourceHandWorld[k]) || !IsFinite(hands.sourceRotationWorld[k]) ||
        !IsFinite(hands.targetRotationWorld[k]) || !IsFinite(hands.anchors[k].aWorld) ||
        !IsFinite(hands.anchors[k].bWorld) ||
        !(std::isfinite(hands.anchors[k].distance) && hands.anchors[k].distance >= 0.0f))
      AppendError(&errors, k == 0 ? "hands: the left hand is not finite"
                                  : "hands: the right hand is not finite");
    if (hands.anchors[k].known && hands.anchors[k].trunk && hands.trunkSurface == nullptr)
      AppendError(&errors, "hands: an anchor on the trunk needs trunkSurface");
  }
  if (rounds < 0 || rounds > kMaxArmPairRounds)
    AppendError(&errors, "rounds " + std::to_string(rounds) + " is outside [0, " +
                             std::to_string(kMaxArmPairRounds) + "]");
  for (const glm::vec3& f : {sourceForwardWorld, targetForwardWorld})
    if (!IsFinite(f) || std::fabs(glm::length(f) - 1.0f) > 1e-3f)
      AppendError(&errors, "the forward directions must be finite unit vectors");
  for (int k = 0; k < 2; ++k) {
    // A literal, not a std::string: Validate runs every frame and must not allocate.
    const char* name = k == 0 ? "left arm" : "right arm";
    const ArmChain& a = arms[k];
    if (!IsFinite(a.shoulderWorld) || !IsFinite(a.elbowWorld) || !IsFinite(a.handWorld)) {
      AppendError(&errors, std::string(name) + " is not finite");
    } else if (!(glm::length(a.elbowWorld - a.shoulderWorld) > 0.0f) ||
               !(glm::length(a.handWorld - a.elbowWorld) > 0.0f)) {
      AppendError(&errors, std::string("ZeroLengthBone: the ") + name + " has a bone of length 0");
    }
    if (!(std::isfinite(upperRadius[k]) && upperRadius[k] >= 0.0f &&
          std::isfinite(lowerRadius[k]) && lowerRadius[k] >= 0.0f))
      AppendError(&errors, std::string(name) + ": radii must be finite and >= 0");
    const HandAnchorOnArm& h = handAnchors[k];
    if (!(h.weight >= 0.0f && h.weight <= 1.0f))
      AppendError(&errors, std::string(name) + ": hand anchor weight must be in [0, 1]");
    if (!(std::isfinite(h.axisDistance) && h.axisDistance >= 0.0f))
      AppendError(&errors,
                  std::string(name) + ": hand anchor axisDistance must be finite and >= 0");
    if (h.weight > 0.0f &&
        (static_cast<int>(h.segment) < 0 || static_cast<int>(h.segment) >= kLimbSegmentCount ||
         LimbOf(h.segment) != static_cast<Limb>(1 - k)))
      AppendError(&errors,
                  std::string(name) + ": hand anchor segment must be one of the other arm's");
  }
  if (sourceSurface != nullptr) {
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      const SurfaceCapsule& c = sourceSurface->capsules[s];
      if (!IsArmSegment(static_cast<LimbSegment>(s))) continue;
      if (!IsFinite(c.startWorld) || !IsFinite(c.endWorld) || !std::isfinite(c.radius))
        AppendError(&errors, "sourceSurface: arm capsule " + std::to_string(s) + " is not finite");
    }
  }
  if (clearances != nullptr) {
    for (const TrunkClearance& c : clearances->arms)
      if (c.active && (!IsFinite(c.normalWorld) || !std::isfinite(c.elbowBound)))
        AppendError(&errors, "clearances: an active clearance is not finite");
  }
  if (errors.empty()) return Status::Ok();
  return Status::Error("RefineArmPair: " + errors);
}

namespace {

using ArmPair = std::array<ArmChain, 2>;

// What the source says about the pair: the allowed depth of each cross-arm pair (upper/lower of
// the left x of the right), scaled, and the forearms' order and how much it counts.
struct SourceArms {
  float allowed[2][2];
  float handsWeight = 0.0f;  // how much the hands touch each other
  float handsGap = 0.0f;     // their scaled gap, metres
  float orderSign = 1.0f;
  float orderWeight = 0.0f;
  float orderWanted = 0.0f;
};

bool ShapesKnown(const std::array<const EffectorShape*, 2>& shapes) {
  return shapes[0] != nullptr && shapes[1] != nullptr && shapes[0]->calibrated &&
         shapes[1]->calibrated;
}

// The gap between the two hands' skins along the line between their joints: the joints' distance
// less each hand's extent toward the other (a support-point estimate, as EffectorGap measures a
// hand against an element). False when it is unknown (no shapes, or the joints coincide).
bool HandsGap(const std::array<const EffectorShape*, 2>& shapes,
              const std::array<glm::vec3, 2>& handWorld,
              const std::array<glm::quat, 2>& rotationWorld, float* gap) {
  if (!ShapesKnown(shapes)) return false;
  const glm::vec3 leftToRight = handWorld[1] - handWorld[0];
  const float distance = glm::length(leftToRight);
  if (!(distance > 1e-6f)) return false;
  const glm::vec3 u = leftToRight / distance;
  *gap = distance - EffectorExtent(*shapes[0], glm::conjugate(rotationWorld[0]) * u) -
         EffectorExtent(*shapes[1], glm::conjugate(rotationWorld[1]) * -u);
  return true;
}

SourceArms MeasureSourceArms(const RefineArmPair& stage) {
  SourceArms source;
  const auto& sc = stage.sourceSurface->capsules;
  const SurfaceCapsule* sourceLeft[2] = {&sc[Index(LimbSegment::kLeftUpperArm)],
                                         &sc[Index(LimbSegment::kLeftLowerArm)]};
  const SurfaceCapsule* sourceRight[2] = {&sc[Index(LimbSegment::kRightUpperArm)],
                                          &sc[Index(LimbSegment::kRightLowerArm)]};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j)
      source.allowed[i][j] = stage.heightRatio *
                             std::max(0.0f, CapsulePenetrationDepth(*sourceLeft[i], *sourceRight[j]));
  const SegmentPair sourceForearms =
      ClosestPointsBetweenSegments(sourceLeft[1]->startWorld, sourceLeft[1]->endWorld,
                                   sourceRight[1]->startWorld, sourceRight[1]->endWorld);
  const float sourceOrder =
      glm::dot(sourceForearms.pointFirst - sourceForearms.pointSecond, stage.sourceForwardWorld);
  source.orderSign = sourceOrder >= 0.0f ? 1.0f : -1.0f;
  const float sourceForearmGap =
      sourceForearms.distance - sourceLeft[1]->radius - sourceRight[1]->radius;
  // Where the source order is near 0 its sign says nothing (and flips): it fades in over
  // orderFadeIn of the source height, so the correction is continuous as the source forearms pass.
  const float height = stage.sourceHeight;
  source.orderWeight =
      (1.0f - Smoothstep(stage.orderFullGap * height, stage.orderNoGap * height,
                         sourceForearmGap)) *
      Smoothstep(0.0f, stage.orderFadeIn * height, std::fabs(sourceOrder));
  // Half the scaled source separation: enough to keep the order, not a new contact.
  source.orderWanted = 0.5f * stage.heightRatio * std::fabs(sourceOrder);
  float sourceHandsGap = 0.0f;
  if (stage.handPair && HandsGap(stage.hands.sourceShape, stage.hands.sourceHandWorld,
                                 stage.hands.sourceRotationWorld, &sourceHandsGap)) {
    // Where the source forearms touch each other too (clapping), the forearm pairs and the planes
    // already hold the arms together; pulling the hands as well took CesiumMan's forearms apart.
    source.handsWeight =
        (1.0f - Smoothstep(stage.handsFullGap * height, stage.handsNoGap * height,
                           sourceHandsGap)) *
        Smoothstep(stage.orderFullGap * height, stage.orderNoGap * height, sourceForearmGap);
    source.handsGap = stage.heightRatio * sourceHandsGap;
  }
  return source;
}

// Segment k of arm a: 0 upper (shoulder, elbow), 1 lower (elbow, hand).
glm::vec3 SegmentStart(const ArmPair& now, int a, int k) {
  return k == 0 ? now[a].shoulderWorld : now[a].elbowWorld;
}
glm::vec3 SegmentEnd(const ArmPair& now, int a, int k) {
  return k == 0 ? now[a].elbowWorld : now[a].handWorld;
}

// Cross-arm pairs deeper into each other than the source allows are pushed apart along the line
// of their closest points (left minus right); through each other, along the source's order.
// True when one was.
bool SeparateArms(const RefineArmPair& stage, const SourceArms& source, const ArmPair& now,
                  float tiny, Corrections* c) {
  auto radius = [&](int a, int k) { return k == 0 ? stage.upperRadius[a] : stage.lowerRadius[a]; };
  bool any = false;
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const SegmentPair p = ClosestPointsBetweenSegments(
          SegmentStart(now, 0, i), SegmentEnd(now, 0, i), SegmentStart(now, 1, j),
          SegmentEnd(now, 1, j));
      const float excess = radius(0, i) + radius(1, j) - p.distance - source.allowed[i][j];
      if (!(excess > 0.0f)) continue;
      const glm::vec3 n = p.distance > tiny ? (p.pointFirst - p.pointSecond) / p.distance
                                            : source.orderSign * stage.targetForwardWorld;
      MoveSegmentPoint(0, i == 1, p.s, 0.5f * excess * n, c);
      MoveSegmentPoint(1, j == 1, p.t, -0.5f * excess * n, c);
      any = true;
    }
  }
  return any;
}

// Each hand anchored on the other arm back to its axis distance, and each elbow out of its trunk
// clearance. True when one moved.
bool AnchorHandsAndClearElbows(const RefineArmPair& stage, const ArmPair& now, float tiny,
                               Corrections* c) {
  bool any = false;
  for (int a = 0; a < 2; ++a) {
    const HandAnchorOnArm& h = stage.handAnchors[a];
    if (h.weight > 0.0f) {
      const int other = 1 - a;
      const bool lower = LowerSegment(static_cast<Limb>(other)) == h.segment;
      const SegmentPoint q = ClosestPointOnSegment(
          now[a].handWorld, SegmentStart(now, other, lower ? 1 : 0),
          SegmentEnd(now, other, lower ? 1 : 0));
      const glm::vec3 away = now[a].handWorld - q.point;
      const float distance = glm::length(away);
      if (distance > tiny && distance != h.axisDistance) {
        c->hand[a] += (h.weight * (h.axisDistance - distance) / distance) * away;
        any = true;
      }
    }
    if (stage.clearances != nullptr && stage.clearances->arms[a].active) {
      const TrunkClearance& t = stage.clearances->arms[a];
      const float depth = t.elbowBound - glm::dot(t.normalWorld, now[a].elbowWorld);
      if (depth > 0.0f) {
        c->elbow[a] += depth * t.normalWorld;
        any = true;
      }
    }
  }
  return any;
}

// The nearest point of the trunk/head mesh.
glm::vec3 ClosestPointOnMesh(const PosedSurface& surface, const glm::vec3& p) {
  glm::vec3 best = surface.triangles[0].aWorld;
  float bestDistance = 3.4e38f;
  for (const SurfaceTriangle& t : surface.triangles) {
    const glm::vec3 q = ClosestPointOnTriangle(p, t.aWorld, t.bWorld, t.cWorld).point;
    const float d = glm::dot(p - q, p - q);
    if (d < bestDistance) {
      bestDistance = d;
      best = q;
    }
  }
  return best;
}

// The nearest point of the element hand a is held by (HandPairInput::anchors, known).
glm::vec3 ClosestPointOnElement(const HandPairInput& hands, int a, const glm::vec3& p) {
  const HandAnchorOnElement& e = hands.anchors[a];
  return e.trunk ? ClosestPointOnMesh(*hands.trunkSurface, p)
                 : ClosestPointOnSegment(p, e.aWorld, e.bWorld).point;
}

// Hands that touch each other on the source come as near each other as the source's scaled gap:
// where the target gap exceeds it by more than a dead band, the excess beyond the band moves the
// two hands toward each other along the line between them, half each, weighted by how much the
// source hands touch. One-sided: hands nearer than the source's gap are not pushed apart, since
// along the joints' line the support-point extents misjudge palms that face each other (clapping
// sank deeper; docs/choices.md "Hands that touch each other"). Each hand loses the part of that
// move that goes into the element nearest it and is brought back to that element where it has
// come farther from it than its target or the IK had it (beyond the band, by the pair's weight):
// a pair meeting over a wider belly or head slides over it instead of sinking into it or leaving
// it. True when a hand was moved.
bool KeepHandsTogether(const RefineArmPair& stage, const SourceArms& source, const ArmPair& now,
                       const std::array<float, 2>& heldDistance, float tiny, Corrections* c) {
  if (!(source.handsWeight > 0.0f)) return false;
  const std::array<glm::vec3, 2> handWorld{now[0].handWorld, now[1].handWorld};
  float gap = 0.0f;
  if (!HandsGap(stage.hands.targetShape, handWorld, stage.hands.targetRotationWorld, &gap))
    return false;
  const float band = stage.handsDeadBand * stage.sourceHeight * stage.heightRatio;
  const float beyond = std::max(0.0f, gap - source.handsGap - band);
  const glm::vec3 u = glm::normalize(handWorld[1] - handWorld[0]);
  bool any = false;
  for (int a = 0; a < 2; ++a) {
    glm::vec3 move = ((a == 0 ? 0.5f : -0.5f) * source.handsWeight * beyond) * u;
    const HandAnchorOnElement& e = stage.hands.anchors[a];
    if (e.known) {
      const glm::vec3 away = handWorld[a] - ClosestPointOnElement(stage.hands, a, handWorld[a]);
      const float distance = glm::length(away);
      if (distance > tiny) {
        const glm::vec3 n = away / distance;
        const float into = glm::dot(move, n);
        if (into < 0.0f) move -= into * n;
        // Back toward the element where the hand has come off it (beyond the band).
        const float off = std::max(0.0f, distance - heldDistance[a] - band);
        move -= (source.handsWeight * off) * n;
      }
    }
    if (move != glm::vec3(0.0f)) {
      c->hand[a] += move;
      any = true;
    }
  }
  return any;
}

// The crossed forearms' order, on the moved arms: it has the last word, since the clearance
// pushing both elbows out of the chest is what swaps crossed forearms (CMU 05_03). True when the
// forearms were moved.
bool KeepForearmOrder(const RefineArmPair& stage, const SourceArms& source,
                      const std::array<float, 2>& l1, const std::array<float, 2>& l2,
                      ArmPair* now) {
  if (!(source.orderWeight > 0.0f)) return false;
  const SegmentPair p = ClosestPointsBetweenSegments((*now)[0].elbowWorld, (*now)[0].handWorld,
                                                     (*now)[1].elbowWorld, (*now)[1].handWorld);
  const float order = glm::dot(p.pointFirst - p.pointSecond, stage.targetForwardWorld);
  const float missing = source.orderWanted - source.orderSign * order;
  if (!(missing > 0.0f)) return false;
  Corrections o;
  const glm::vec3 delta =
      (0.5f * source.orderWeight * missing * source.orderSign) * stage.targetForwardWorld;
  MoveSegmentPoint(0, true, p.s, delta, &o);
  MoveSegmentPoint(1, true, p.t, -delta, &o);
  for (int a = 0; a < 2; ++a)
    MoveArm(l1[a], l2[a], (*now)[a].handWorld + o.hand[a], (*now)[a].elbowWorld + o.elbow[a],
            &(*now)[a]);
  return true;
}

}  // namespace

Status RefineArmPair::Run() const {
  assert(Validate().ok());
  ArmPair now = arms;
  std::array<float, 2> l1, l2;
  for (int k = 0; k < 2; ++k) {
    l1[k] = glm::length(arms[k].elbowWorld - arms[k].shoulderWorld);
    l2[k] = glm::length(arms[k].handWorld - arms[k].elbowWorld);
  }
  const SourceArms source = MeasureSourceArms(*this);
  const float tiny = 1e-6f * (l1[0] + l2[0]);
  // How far from its element each hand may come: its target's distance, or the IK's where that
  // left it farther (the pair only undoes its own lifting).
  std::array<float, 2> heldDistance{0.0f, 0.0f};
  for (int a = 0; a < 2; ++a)
    if (hands.anchors[a].known)
      heldDistance[a] = std::max(
          hands.anchors[a].distance,
          glm::length(arms[a].handWorld - ClosestPointOnElement(hands, a, arms[a].handWorld)));
  for (int round = 0; round < rounds; ++round) {
    Corrections c;
    // Nothing violated: the arms are left exactly as they are.
    const bool separated = SeparateArms(*this, source, now, tiny, &c);
    const bool anchored = AnchorHandsAndClearElbows(*this, now, tiny, &c);
    const bool together = KeepHandsTogether(*this, source, now, heldDistance, tiny, &c);
    // An arm no correction acts on stays exactly where it is.
    for (int a = 0; a < 2; ++a)
      if (c.hand[a] != glm::vec3(0.0f) || c.elbow[a] != glm::vec3(0.0f))
        MoveArm(l1[a], l2[a], now[a].handWorld + c.hand[a], now[a].elbowWorld + c.elbow[a],
                &now[a]);
    const bool ordered = KeepForearmOrder(*this, source, l1, l2, &now);
    if (!separated && !anchored && !together && !ordered) break;
  }
  *output = now;
  return Status::Ok();
}

}  // namespace egomap
