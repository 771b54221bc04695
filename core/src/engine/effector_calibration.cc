// Hands and feet fitted to their skin or estimated (docs/body-surface.md "Hands and feet").
#include "engine/effector_calibration.h"

#include <algorithm>
#include <cmath>

namespace egomap::internal {
namespace {

// Human ratios (docs/body-surface.md "Hands and feet"): hand length 0.108 H, palm half-thickness
// 0.07 and half-width 0.23 of the hand length; foot length 0.152 H, the heel 0.22 of it behind the
// ankle, half-width 0.19 of it; the wrist / ankle ring 0.85 / 0.75 of the forearm / shank radius.
constexpr float kHandLengthOfHeight = 0.108f;
constexpr float kPalmHalfThicknessOfHand = 0.07f;
constexpr float kPalmHalfWidthOfHand = 0.23f;
constexpr float kFootLengthOfHeight = 0.152f;
constexpr float kHeelOfFoot = 0.22f;
constexpr float kFootHalfWidthOfFoot = 0.19f;
constexpr float kWristRingOfForearm = 0.85f;
constexpr float kAnkleRingOfShank = 0.75f;
// Skin: at least this many vertices near the joint; a vertex counts within this many estimated
// effector lengths of the joint (farther ones are props or a skin far from its bones).
constexpr int kMinEffectorVertices = 12;
constexpr float kMaxReachOfLength = 1.6f;
// The limb's own skin counts within this share of its lower segment from the end joint.
constexpr float kEndRingOfSegment = 0.08f;
// A fitted effector reaching less than this share of the estimate along the hand / the foot is
// missing its palm and fingers / its toes.
constexpr float kMinReachOfEstimate = 0.4f;
// Contact points of a fitted effector (docs/body-surface.md "Hands and feet"): the palm's centre
// at this share of the hand's reach from the wrist (the palm is about 0.6 of the hand length);
// the ball of the foot at this share of the foot's length from the heel.
constexpr float kPalmCentreOfReach = 0.3f;
constexpr float kBallOfFoot = 0.7f;

struct EffectorFrame {
  glm::vec3 jointWorld;
  glm::quat rotationWorld;  // the end bone's canonical rotation at rest
  glm::vec3 ToCanonical(const glm::vec3& p) const {
    return glm::inverse(rotationWorld) * (p - jointWorld);
  }
};

EffectorFrame FrameOf(const CharacterRig& c, HumanBone bone) {
  return {c.restPose.positionWorld[Index(bone)], c.restPose.rotationWorld[Index(bone)]};
}

bool IsArm(Limb limb) { return limb == Limb::kLeftArm || limb == Limb::kRightArm; }

float HandLength(const CharacterRig& c, const BodyMeasurements& m) {
  return m.handLength > 0.0f ? m.handLength : kHandLengthOfHeight * c.height;
}
float FootLength(const CharacterRig& c, const BodyMeasurements& m) {
  return m.footLength > 0.0f ? m.footLength : kFootLengthOfHeight * c.height;
}
float AnkleHeight(const CharacterRig& c, HumanBone foot) {
  const float h = glm::dot(c.restPose.positionWorld[Index(foot)], c.upWorld) - c.floorY;
  return std::clamp(h, 0.02f * c.height, 0.08f * c.height);
}

// Canonical directions of the palm (the side that faces down at rest, or the body's midline when
// the arm hangs straight) and of the sole (down at rest).
glm::vec3 PalmDirection(const CharacterRig& c, Limb limb) {
  const EffectorFrame f = FrameOf(c, LimbEndBone(limb));
  const glm::vec3 down = glm::inverse(f.rotationWorld) * (-c.upWorld);
  if (std::fabs(down.x) > 0.3f) return glm::vec3(down.x > 0.0f ? 1.0f : -1.0f, 0, 0);
  const glm::vec3 left = glm::cross(c.upWorld, c.forwardWorld);
  const glm::vec3 medial =
      glm::inverse(f.rotationWorld) * (limb == Limb::kLeftArm ? -left : left);
  return glm::vec3(medial.x >= 0.0f ? 1.0f : -1.0f, 0, 0);
}
glm::vec3 SoleDirection(const CharacterRig& c, Limb limb) {
  return glm::normalize(glm::inverse(FrameOf(c, LimbEndBone(limb)).rotationWorld) * (-c.upWorld));
}
// The body's forward in the foot's canonical frame, perpendicular to the sole direction.
glm::vec3 FootForward(const CharacterRig& c, Limb limb) {
  const glm::vec3 down = SoleDirection(c, limb);
  const glm::vec3 forward = glm::inverse(FrameOf(c, LimbEndBone(limb)).rotationWorld) * c.forwardWorld;
  return glm::normalize(forward - glm::dot(forward, down) * down);
}

// Ellipsoid (centre, three orthonormal axes, half-lengths) and ring (centre, normal, radius), in
// the effector's canonical frame.
struct Ellipsoid {
  glm::vec3 centre;
  glm::vec3 axis[3];
  float half[3];
  glm::vec3 Support(const glm::vec3& d) const {
    glm::vec3 offset(0.0f);
    float norm = 0.0f;
    for (int i = 0; i < 3; ++i) norm += half[i] * half[i] * glm::dot(d, axis[i]) * glm::dot(d, axis[i]);
    norm = std::sqrt(std::max(norm, 1e-20f));
    for (int i = 0; i < 3; ++i) offset += axis[i] * (half[i] * half[i] * glm::dot(d, axis[i]) / norm);
    return centre + offset;
  }
};
struct Ring {
  glm::vec3 centre, normal;
  float radius;
  glm::vec3 Support(const glm::vec3& d) const {
    glm::vec3 radial = d - glm::dot(d, normal) * normal;
    const float length = glm::length(radial);
    if (!(length > 1e-6f)) return centre;
    return centre + radius * radial / length;
  }
};

// The analytic shape's support points (the larger of the ellipsoid's and the ring's in each
// direction) and its contact points.
EffectorShape ShapeFromAnalytic(const Ellipsoid& body, const Ring& ring,
                                const std::array<glm::vec3, kContactPointCount>& contactDirection) {
  EffectorShape shape;
  for (int k = 0; k < kEffectorDirectionCount; ++k) {
    const glm::vec3 d = EffectorDirection(k);
    const glm::vec3 a = body.Support(d), b = ring.Support(d);
    shape.pointCanonical[k] = glm::dot(a, d) >= glm::dot(b, d) ? a : b;
  }
  for (int k = 0; k < kContactPointCount; ++k) shape.contactPointCanonical[k] = body.Support(contactDirection[k]);
  shape.calibrated = true;
  return shape;
}

EffectorShape EstimateHand(const CharacterRig& c, Limb limb, const BodyMeasurements& m) {
  const float hl = HandLength(c, m);
  const glm::vec3 palm = PalmDirection(c, limb);
  Ellipsoid body{{0, 0.5f * hl, 0},
                 {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},
                 {kPalmHalfThicknessOfHand * hl, 0.5f * hl, kPalmHalfWidthOfHand * hl}};
  const float lar = m.lowerArmRadius;
  const Ring ring{{0, 0, 0}, {0, 1, 0}, kWristRingOfForearm * lar};
  // Palm and back: the middle of each face at the palm's centre, as on a skin (FitEffectorsToSkin);
  // fingertip: the far end.
  EffectorShape shape = ShapeFromAnalytic(body, ring, {palm, -palm, glm::vec3(0, 1, 0)});
  const float centre = kPalmCentreOfReach * hl;
  const float across = (centre - body.centre.y) / body.half[1];
  const float thickness = body.half[0] * std::sqrt(std::max(0.0f, 1.0f - across * across));
  shape.contactPointCanonical[0] = glm::vec3(0, centre, 0) + thickness * palm;
  shape.contactPointCanonical[1] = glm::vec3(0, centre, 0) - thickness * palm;
  return shape;
}

EffectorShape EstimateFoot(const CharacterRig& c, Limb limb, const BodyMeasurements& m) {
  const float fl = FootLength(c, m);
  const float ah = AnkleHeight(c, LimbEndBone(limb));
  const glm::quat inverse = glm::inverse(FrameOf(c, LimbEndBone(limb)).rotationWorld);
  const glm::vec3 down = glm::normalize(inverse * (-c.upWorld));
  glm::vec3 forward = inverse * c.forwardWorld;
  forward = glm::normalize(forward - glm::dot(forward, down) * down);
  const glm::vec3 side = glm::cross(down, forward);
  const float length = 0.5f * fl;
  Ellipsoid body{down * (0.55f * ah) + forward * (length - kHeelOfFoot * fl),
                 {side, down, forward},
                 {kFootHalfWidthOfFoot * fl, 0.45f * ah, length}};
  const Ring ring{{0, 0, 0}, glm::vec3(0, 1, 0), kAnkleRingOfShank * m.lowerLegRadius};
  // Heel, sole (under the ball: down and 0.3 forward), toe.
  return ShapeFromAnalytic(body, ring,
                           {-forward, glm::normalize(down + 0.3f * forward), forward});
}

// The fingertip, heel and toe of a fitted effector: the skin point farthest along a direction.
glm::vec3 FarthestPoint(const std::vector<glm::vec3>& points, const glm::vec3& direction) {
  glm::vec3 best = points.front();
  for (const glm::vec3& p : points)
    if (glm::dot(p, direction) > glm::dot(best, direction)) best = p;
  return best;
}

// The support, toward d (perpendicular to the axis), of the skin's convex hull cut by the plane
// dot(p, axis) = height: the largest over the segments between a point on either side of the plane.
// It is the hull's own section, so a contact point built from it is neither a lone vertex that
// sticks out (a thumb tip beside the palm) nor a vertex far from the band a low-poly hand or foot
// has no vertex in, and mirrored skins give mirrored points.
float SectionSupport(const std::vector<glm::vec3>& points, const glm::vec3& axis, float height,
                     const glm::vec3& d) {
  float best = -3.4e38f;
  for (const glm::vec3& a : points) {
    const float ha = glm::dot(a, axis);
    if (ha > height) continue;
    for (const glm::vec3& b : points) {
      const float hb = glm::dot(b, axis);
      if (hb < height) continue;
      const float span = hb - ha;
      const float t = span > 1e-9f ? (height - ha) / span : 0.0f;
      best = std::max(best, glm::dot(a + t * (b - a), d));
    }
  }
  return best;
}

// A face's centre on the hull's section at `height` along the axis: `normal` (perpendicular to
// the axis) out of the face, `side` across it; the point is the section's extreme toward the
// normal, in the middle of its extent across.
glm::vec3 FaceCentreOnSection(const std::vector<glm::vec3>& points, const glm::vec3& axis,
                              float height, const glm::vec3& normal, const glm::vec3& side) {
  const float out = SectionSupport(points, axis, height, normal);
  const float across =
      0.5f * (SectionSupport(points, axis, height, side) - SectionSupport(points, axis, height, -side));
  return height * axis + out * normal + across * side;
}

}  // namespace

std::array<EffectorShape, kEffectorCount> EstimateEffectors(const CharacterRig& c,
                                                            const BodyMeasurements& m) {
  std::array<EffectorShape, kEffectorCount> out;
  for (int l = 0; l < kEffectorCount; ++l) {
    const Limb limb = static_cast<Limb>(l);
    out[l] = IsArm(limb) ? EstimateHand(c, limb, m) : EstimateFoot(c, limb, m);
  }
  return out;
}

std::array<EffectorShape, kEffectorCount> FitEffectorsToSkin(const CharacterRig& c,
                                                             const std::vector<OwnedPoint>& skin,
                                                             const BodyMeasurements& estimate,
                                                             std::vector<std::string>* warnings) {
  const std::array<EffectorShape, kEffectorCount> estimated = EstimateEffectors(c, estimate);
  std::array<EffectorShape, kEffectorCount> out = estimated;
  std::array<bool, kEffectorCount> fromSkin{};
  std::vector<glm::vec3> points;
  for (int l = 0; l < kEffectorCount; ++l) {
    const Limb limb = static_cast<Limb>(l);
    const HumanBone end = LimbEndBone(limb), mid = LimbMidBone(limb);
    const HumanBone toes = l == Index(Limb::kLeftLeg)    ? HumanBone::kLeftToes
                           : l == Index(Limb::kRightLeg) ? HumanBone::kRightToes
                                                         : end;
    const EffectorFrame frame = FrameOf(c, end);
    const glm::vec3 midWorld = c.restPose.positionWorld[Index(mid)];
    const glm::vec3 segment = frame.jointWorld - midWorld;
    const float segment2 = std::max(glm::dot(segment, segment), 1e-12f);
    const float reach = kMaxReachOfLength * (IsArm(limb) ? HandLength(c, estimate) : FootLength(c, estimate));
    points.clear();
    int own = 0;  // the effector's own vertices (the end ring alone is no hand)
    for (const OwnedPoint& s : skin) {
      if (glm::length(s.positionWorld - frame.jointWorld) > reach) continue;
      const bool effector = s.owner == Index(end) || s.owner == Index(toes);
      // The limb's end ring (the wrist / ankle skin the forearm / shank owns).
      const bool ring =
          s.owner == Index(mid) &&
          glm::dot(s.positionWorld - midWorld, segment) / segment2 >= 1.0f - kEndRingOfSegment;
      own += effector;
      if (effector || ring) points.push_back(frame.ToCanonical(s.positionWorld));
    }
    if (own < kMinEffectorVertices) {
      warnings->push_back(std::string(EffectorName(limb)) + ": " + std::to_string(own) +
                          " skin vertices near the joint, shape estimated from the measurements");
      continue;
    }
    EffectorShape& shape = out[l];
    EffectorShape fitted;
    fitted.pointCanonical = SupportPoints(points.data(), static_cast<int>(points.size()));
    // A hand without its palm and fingers (only the wrist's vertices are the hand's), a foot
    // without its toes: the estimate.
    const glm::vec3 along = IsArm(limb) ? glm::vec3(0, 1, 0) : FootForward(c, limb);
    const float reachFitted = EffectorExtent(fitted, along);
    const float reachEstimate = EffectorExtent(shape, along);
    if (reachFitted < kMinReachOfEstimate * reachEstimate) {
      warnings->push_back(std::string(EffectorName(limb)) + ": the skin reaches " +
                          std::to_string(reachFitted) + " m from the joint (estimate " +
                          std::to_string(reachEstimate) + "), shape estimated from the measurements");
      continue;
    }
    shape.pointCanonical = fitted.pointCanonical;
    if (IsArm(limb)) {
      // Palm and back: the middle of each face at the palm's centre, kPalmCentreOfReach of the
      // way from the wrist to the fingertip.
      const glm::vec3 palm = PalmDirection(c, limb), side = glm::cross(palm, along);
      const float centre = kPalmCentreOfReach * reachFitted;
      shape.contactPointCanonical = {FaceCentreOnSection(points, along, centre, palm, side),
                                     FaceCentreOnSection(points, along, centre, -palm, side),
                                     FarthestPoint(points, along)};
    } else {
      // The sole under the ball of the foot, kBallOfFoot of the way from the heel to the toe.
      const glm::vec3 down = SoleDirection(c, limb), side = glm::cross(down, along);
      const float heel = EffectorExtent(fitted, -along);
      const float ball = -heel + kBallOfFoot * (reachFitted + heel);
      shape.contactPointCanonical = {FarthestPoint(points, -along),
                                     FaceCentreOnSection(points, along, ball, down, side),
                                     FarthestPoint(points, along)};
    }
    shape.calibrated = true;
    fromSkin[l] = true;
  }
  // The two hands (feet) of a body are calibrated alike: where one falls back to the estimate
  // the other does too, so a low-poly skin whose hands straddle the vertex count does not get a
  // fitted hand beside an estimated one (the mirror invariant, stamenov_girl).
  for (int l = 0; l < kEffectorCount; l += 2) {
    if (fromSkin[l] == fromSkin[l + 1]) continue;
    const int fitted = fromSkin[l] ? l : l + 1, other = fromSkin[l] ? l + 1 : l;
    out[fitted] = estimated[fitted];
    warnings->push_back(std::string(EffectorName(static_cast<Limb>(fitted))) +
                        ": estimated from the measurements as " +
                        EffectorName(static_cast<Limb>(other)) + " is, so the pair stays alike");
  }
  return out;
}

}  // namespace egomap::internal
