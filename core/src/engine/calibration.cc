// Calibration of the body surface approximation (METHOD.md section 2, docs/body-surface.md):
// from the skin, from Table 1 measurements, or from the bones alone.
#include "engine/calibration.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <glm/gtc/constants.hpp>
#include <vector>

#include "engine/body_surface_internal.h"
#include "engine/effector_calibration.h"
#include "engine/geometry.h"

namespace egomap {
namespace {

using internal::GetTrunkVertexSpec;
using internal::TrunkLevel;
using internal::TrunkVertexSpec;

// Ring heights as fractions from the hip line (mid upperLeg joints) to the shoulder line (mid
// upperArm joints); the neck ring between the neck and head joints.
constexpr float kHipsLevel = 0.08f;
constexpr float kBellyLevel = 0.30f;
constexpr float kChestLevel = 0.80f;
constexpr float kNeckLevel = 0.35f;
// Measurement shapes (docs/body-surface.md "From measurements").
constexpr float kTrunkForwardShift = 0.10f;  // ellipse centre ahead of the joint axis, x depth
constexpr float kHipsDepthOfBelly = 0.90f;
constexpr float kHipsDepthOfWidth = 0.60f;
constexpr float kBellyWidthOfHips = 0.90f;
constexpr float kChestWidthOfShoulders = 0.80f;
constexpr float kChestWidthOfBelly = 0.90f;
constexpr float kChestDepthOfBelly = 0.75f;
constexpr float kChestDepthOfWidth = 0.70f;
constexpr float kNeckRadiusOfHead = 0.26f;
constexpr float kHeadHalfWidthOfSize = 0.34f;
constexpr float kHeadHalfDepthOfSize = 0.42f;
constexpr float kHeadForwardOfSize = 0.05f;
constexpr float kHeadSizeOfTopToHeadJoint = 1.4f;
constexpr float kHeadSizeMinOfHeight = 0.12f;
constexpr float kHeadSizeMaxOfHeight = 0.30f;
// Bones-only estimate: appendix Table 1, woman (cm / height 168 cm).
constexpr float kTable1WomanHeight = 168.0f;
constexpr float kUpperArmRadiusOfHeight = 5.0f / kTable1WomanHeight;
constexpr float kLowerArmRadiusOfHeight = 4.0f / kTable1WomanHeight;
constexpr float kUpperLegRadiusOfHeight = 8.0f / kTable1WomanHeight;
constexpr float kLowerLegRadiusOfHeight = 4.0f / kTable1WomanHeight;
constexpr float kBellyThicknessOfHeight = 16.0f / kTable1WomanHeight;
// Skin: axial window and minimum sample count for a capsule radius; ray hit acceptance.
constexpr float kAxialMin = 0.2f;
constexpr float kAxialMax = 0.8f;
constexpr size_t kMinRadiusSamples = 4;
constexpr float kMaxHitOfEstimate = 2.5f;
constexpr float kMaxHitOfHeight = 0.25f;
// A fitted capsule radius above this share of the height is a skin far from its bones.
constexpr float kMaxRadiusOfHeight = 0.12f;
constexpr float kMaxHeadOffsetOfHeight = 0.25f;
// Faces on the skin: passes; skin vertices fade out between these shares of the height from the
// mesh; triangles within the band of a skin vertex's nearest share it; a vertex moves fully when
// its weight sum is above 1.5 x this (fading to none at 0.5 x), by at most this share per pass.
constexpr int kFacePasses = 3;
constexpr float kFaceFitFadeOfHeight = 0.06f;
constexpr float kMaxFaceFitOfHeight = 0.08f;
constexpr float kFaceShareBandOfHeight = 0.005f;
constexpr float kMinFaceFitWeight = 2.0f;
// The analytic body's points for the same fit: rows along the trunk (and the head's latitudes),
// points around each row.
constexpr int kAnalyticRows = 32;
constexpr int kAnalyticColumns = 48;
constexpr float kMaxFaceShiftOfHeight = 0.02f;

// Body frame at rest: x = left, y = up, z = forward (left = up x forward, so the same handedness
// as the canonical frame: X = Y x Z).
struct BodyFrame {
  glm::vec3 left{1, 0, 0}, up{0, 1, 0}, forward{0, 0, 1};
  glm::vec3 ToWorld(const glm::vec3& body) const {
    return left * body.x + up * body.y + forward * body.z;
  }
  glm::vec3 ToBody(const glm::vec3& world) const {
    return {glm::dot(world, left), glm::dot(world, up), glm::dot(world, forward)};
  }
};

BodyFrame MakeBodyFrame(const CharacterRig& c) {
  BodyFrame f;
  glm::vec3 up = c.upWorld;
  if (!IsFinite(up) || glm::length(up) < 1e-6f) up = {0, 1, 0};
  up = glm::normalize(up);
  glm::vec3 forward = c.forwardWorld - up * glm::dot(c.forwardWorld, up);
  if (!IsFinite(forward) || glm::length(forward) < 1e-6f) {
    forward = glm::vec3(0, 0, 1) - up * up.z;
    if (glm::length(forward) < 1e-6f) forward = glm::vec3(1, 0, 0) - up * up.x;
  }
  f.up = up;
  f.forward = glm::normalize(forward);
  f.left = glm::cross(f.up, f.forward);
  return f;
}

glm::vec3 Pos(const CharacterRig& c, HumanBone b) { return c.restPose.positionWorld[Index(b)]; }

// Where every calibration ray starts, from the rest joints.
struct RestLandmarks {
  BodyFrame frame;
  glm::vec3 hipLine, shoulderLine;
  float hipHeight = 0, shoulderHeight = 0;
  float hipJointDistance = 0, shoulderJointDistance = 0;
  float topHeight = 0;                 // top of the head, along up
  std::array<glm::vec3, 4> trunkAxis;  // hip line, spine, chest, neck
};

Status CheckRestPose(const CharacterRig& c) {
  for (int b = 0; b < kHumanBoneCount; ++b) {
    if (!IsFinite(c.restPose.positionWorld[b]) || !IsFinite(c.restPose.rotationWorld[b]))
      return Status::Error(std::string("calibration: rest pose of ") +
                           HumanBoneName(static_cast<HumanBone>(b)) + " is not finite");
    if (std::fabs(glm::length(c.restPose.rotationWorld[b]) - 1.0f) > 1e-3f)
      return Status::Error(std::string("calibration: rest rotation of ") +
                           HumanBoneName(static_cast<HumanBone>(b)) + " is not a unit quaternion");
  }
  return Status::Ok();
}

Expected<RestLandmarks> MakeLandmarks(const CharacterRig& c, float height) {
  EGOMAP_RETURN_IF_ERROR(CheckRestPose(c));
  if (!(height > 0.0f) || !std::isfinite(height))
    return Status::Error("calibration: the character's height must be positive (got " +
                         std::to_string(height) + ")");
  RestLandmarks l;
  l.frame = MakeBodyFrame(c);
  l.hipLine = 0.5f * (Pos(c, HumanBone::kLeftUpperLeg) + Pos(c, HumanBone::kRightUpperLeg));
  l.shoulderLine = 0.5f * (Pos(c, HumanBone::kLeftUpperArm) + Pos(c, HumanBone::kRightUpperArm));
  l.hipHeight = glm::dot(l.hipLine, l.frame.up);
  l.shoulderHeight = glm::dot(l.shoulderLine, l.frame.up);
  if (!(l.shoulderHeight - l.hipHeight > 0.05f * height))
    return Status::Error(
        "calibration: the upperArm joints are not above the upperLeg joints at rest (shoulder "
        "line " +
        std::to_string(l.shoulderHeight) + ", hip line " + std::to_string(l.hipHeight) + ")");
  // Degenerate widths (joints on the midline) fall back to human ratios so the mesh stays open.
  l.hipJointDistance =
      glm::length(Pos(c, HumanBone::kLeftUpperLeg) - Pos(c, HumanBone::kRightUpperLeg));
  if (l.hipJointDistance < 0.02f * height) l.hipJointDistance = 0.1f * height;
  l.shoulderJointDistance =
      glm::length(Pos(c, HumanBone::kLeftUpperArm) - Pos(c, HumanBone::kRightUpperArm));
  if (l.shoulderJointDistance < 0.04f * height) l.shoulderJointDistance = 0.2f * height;
  l.topHeight = c.floorY * glm::dot(glm::vec3(0, 1, 0), l.frame.up) + height;
  l.trunkAxis = {l.hipLine, Pos(c, HumanBone::kSpine), Pos(c, HumanBone::kChest),
                 Pos(c, HumanBone::kNeck)};
  return l;
}

// Point of the trunk axis polyline at `height` (along up): the first bracketing segment,
// interpolated; outside the polyline, its end's horizontal position. Height is then exact.
glm::vec3 TrunkAxisAt(const RestLandmarks& l, float height) {
  const glm::vec3& up = l.frame.up;
  glm::vec3 point = l.trunkAxis[0];
  bool found = false;
  for (size_t i = 0; i + 1 < l.trunkAxis.size() && !found; ++i) {
    const float h0 = glm::dot(l.trunkAxis[i], up), h1 = glm::dot(l.trunkAxis[i + 1], up);
    const float lo = std::min(h0, h1), hi = std::max(h0, h1);
    if (height >= lo && height <= hi) {
      const float t = hi - lo > 1e-6f ? (height - h0) / (h1 - h0) : 0.0f;
      point = glm::mix(l.trunkAxis[i], l.trunkAxis[i + 1], t);
      found = true;
    }
  }
  if (!found && height > glm::dot(l.trunkAxis.back(), up)) point = l.trunkAxis.back();
  return point + up * (height - glm::dot(point, up));
}

// The analytic body of the measurement calibration (and the skin calibration's fallback).
struct BodyShape {
  float hipsHalfWidth, hipsHalfDepth;
  float bellyHalfWidth, bellyHalfDepth;
  float chestHalfWidth, chestHalfDepth;
  float neckRadius;
  float headSize;
  glm::vec3 headCentre;        // world
  glm::vec3 headSemiAxesBody;  // left, up, forward
  float leftShoulderRadius, rightShoulderRadius;
};

Status CheckMeasurements(const BodyMeasurements& m) {
  std::ostringstream errors;
  const std::pair<const char*, float> required[] = {
      {"height", m.height},
      {"upperArmRadius", m.upperArmRadius},
      {"lowerArmRadius", m.lowerArmRadius},
      {"upperLegRadius", m.upperLegRadius},
      {"lowerLegRadius", m.lowerLegRadius},
      {"bellyThickness", m.bellyThickness},
  };
  for (const auto& [name, value] : required)
    if (!std::isfinite(value) || !(value > 0.0f))
      errors << name << " must be a positive number (got " << value << "); ";
  const std::pair<const char*, float> optional[] = {
      {"headSize", m.headSize}, {"bellyWidth", m.bellyWidth}, {"chestThickness", m.chestThickness}};
  for (const auto& [name, value] : optional)
    if (!std::isfinite(value) || value < 0.0f)
      errors << name << " must be 0 (derive) or a positive number (got " << value << "); ";
  std::string s = errors.str();
  if (s.empty()) return Status::Ok();
  s.resize(s.size() - 2);
  return Status::Error("calibration measurements: " + s);
}

BodyShape MakeShape(const CharacterRig& c, const RestLandmarks& l, const BodyMeasurements& m) {
  BodyShape s;
  const float H = m.height;
  const float hipsWidth = l.hipJointDistance + 2.0f * m.upperLegRadius;
  s.hipsHalfWidth = 0.5f * hipsWidth;
  s.hipsHalfDepth =
      0.5f * std::max(kHipsDepthOfBelly * m.bellyThickness, kHipsDepthOfWidth * hipsWidth);
  const float bellyWidth = m.bellyWidth > 0.0f
                               ? m.bellyWidth
                               : std::max(m.bellyThickness, kBellyWidthOfHips * hipsWidth);
  s.bellyHalfWidth = 0.5f * bellyWidth;
  s.bellyHalfDepth = 0.5f * m.bellyThickness;
  const float chestWidth =
      std::max(kChestWidthOfShoulders * l.shoulderJointDistance, kChestWidthOfBelly * bellyWidth);
  s.chestHalfWidth = 0.5f * chestWidth;
  s.chestHalfDepth =
      0.5f * (m.chestThickness > 0.0f ? m.chestThickness
                                      : std::max(kChestDepthOfBelly * m.bellyThickness,
                                                 kChestDepthOfWidth * chestWidth));
  const glm::vec3 head = Pos(c, HumanBone::kHead);
  const float headHeight = glm::dot(head, l.frame.up);
  float headSize = m.headSize;
  if (!(headSize > 0.0f)) {
    headSize = std::clamp(kHeadSizeOfTopToHeadJoint * (l.topHeight - headHeight),
                          kHeadSizeMinOfHeight * H, kHeadSizeMaxOfHeight * H);
  }
  s.headSize = headSize;
  s.neckRadius = kNeckRadiusOfHead * headSize;
  const float centreHeight = l.topHeight - 0.5f * headSize;
  s.headCentre = head + l.frame.forward * (kHeadForwardOfSize * headSize) +
                 l.frame.up * (centreHeight - headHeight);
  s.headSemiAxesBody = {kHeadHalfWidthOfSize * headSize, 0.5f * headSize,
                        kHeadHalfDepthOfSize * headSize};
  s.leftShoulderRadius = m.upperArmRadius;
  s.rightShoulderRadius = m.upperArmRadius;
  return s;
}

// Ray from `originRel` (body coordinates, relative to the ellipsoid centre, inside it) along unit
// `dirBody`; semi-axes with 0 are unbounded (an elliptic cylinder). Returns the exit distance.
float RayExitEllipsoid(const glm::vec3& originRel, const glm::vec3& dirBody,
                       const glm::vec3& semiAxes) {
  glm::vec3 inv2(0.0f);
  for (int i = 0; i < 3; ++i)
    inv2[i] = semiAxes[i] > 0.0f ? 1.0f / (semiAxes[i] * semiAxes[i]) : 0.0f;
  const float A = glm::dot(dirBody * dirBody, inv2);
  const float B = 2.0f * glm::dot(originRel * dirBody, inv2);
  const float C = glm::dot(originRel * originRel, inv2) - 1.0f;
  if (!(A > 0.0f)) return 0.0f;
  const float disc = std::max(0.0f, B * B - 4.0f * A * C);
  return std::max(0.0f, (-B + std::sqrt(disc)) / (2.0f * A));
}

struct Ray {
  glm::vec3 originWorld;
  glm::vec3 dirWorld;
};

Ray MakeRay(const TrunkVertexSpec& spec, const CharacterRig& c, const RestLandmarks& l,
            const glm::vec3& headCentre) {
  Ray r;
  r.dirWorld = l.frame.ToWorld(internal::SpecDirectionBody(spec));
  const float span = l.shoulderHeight - l.hipHeight;
  switch (spec.level) {
    case TrunkLevel::kHips:
      r.originWorld = TrunkAxisAt(l, l.hipHeight + kHipsLevel * span);
      break;
    case TrunkLevel::kBelly:
      r.originWorld = TrunkAxisAt(l, l.hipHeight + kBellyLevel * span);
      break;
    case TrunkLevel::kChest:
      r.originWorld = TrunkAxisAt(l, l.hipHeight + kChestLevel * span);
      break;
    case TrunkLevel::kLeftShoulder:
      r.originWorld = Pos(c, HumanBone::kLeftUpperArm);
      break;
    case TrunkLevel::kRightShoulder:
      r.originWorld = Pos(c, HumanBone::kRightUpperArm);
      break;
    case TrunkLevel::kNeck:
      r.originWorld = glm::mix(Pos(c, HumanBone::kNeck), Pos(c, HumanBone::kHead), kNeckLevel);
      break;
    case TrunkLevel::kHead:
      r.originWorld = headCentre;
      break;
  }
  return r;
}

// Distance along the ray to the analytic body.
float AnalyticHit(const TrunkVertexSpec& spec, const Ray& ray, const RestLandmarks& l,
                  const BodyShape& s) {
  const glm::vec3 dir = l.frame.ToBody(ray.dirWorld);
  auto ring = [&](float halfWidth, float halfDepth) {
    const glm::vec3 originRel(0.0f, 0.0f, -kTrunkForwardShift * 2.0f * halfDepth);
    return RayExitEllipsoid(originRel, dir, {halfWidth, 0.0f, halfDepth});
  };
  switch (spec.level) {
    case TrunkLevel::kHips:
      return ring(s.hipsHalfWidth, s.hipsHalfDepth);
    case TrunkLevel::kBelly:
      return ring(s.bellyHalfWidth, s.bellyHalfDepth);
    case TrunkLevel::kChest:
      return ring(s.chestHalfWidth, s.chestHalfDepth);
    case TrunkLevel::kLeftShoulder:
      return s.leftShoulderRadius;
    case TrunkLevel::kRightShoulder:
      return s.rightShoulderRadius;
    case TrunkLevel::kNeck:
      return RayExitEllipsoid({}, dir, {s.neckRadius, 0.0f, s.neckRadius});
    case TrunkLevel::kHead: {
      const glm::vec3 originRel = l.frame.ToBody(ray.originWorld - s.headCentre);
      return RayExitEllipsoid(originRel, dir, s.headSemiAxesBody);
    }
  }
  return 0.0f;
}

}  // namespace

namespace internal {
glm::vec3 OffsetInAnchor(const CharacterRig& c, HumanBone anchor, const glm::vec3& pointWorld) {
  const int b = Index(anchor);
  return glm::inverse(c.restPose.rotationWorld[b]) * (pointWorld - c.restPose.positionWorld[b]);
}
}  // namespace internal

namespace {

using internal::OffsetInAnchor;

BodyMeasurements EstimateFromBones(const CharacterRig& c) {
  BodyMeasurements m;
  const float H = c.height;
  m.height = H;
  auto chain = [&](HumanBone a, HumanBone b, HumanBone e) {
    return glm::length(Pos(c, b) - Pos(c, a)) + glm::length(Pos(c, e) - Pos(c, b));
  };
  m.armLength =
      0.5f * (chain(HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm, HumanBone::kLeftHand) +
              chain(HumanBone::kRightUpperArm, HumanBone::kRightLowerArm, HumanBone::kRightHand));
  m.legLength =
      0.5f * (chain(HumanBone::kLeftUpperLeg, HumanBone::kLeftLowerLeg, HumanBone::kLeftFoot) +
              chain(HumanBone::kRightUpperLeg, HumanBone::kRightLowerLeg, HumanBone::kRightFoot));
  m.upperArmRadius = kUpperArmRadiusOfHeight * H;
  m.lowerArmRadius = kLowerArmRadiusOfHeight * H;
  m.upperLegRadius = kUpperLegRadiusOfHeight * H;
  m.lowerLegRadius = kLowerLegRadiusOfHeight * H;
  m.bellyThickness = kBellyThicknessOfHeight * H;
  return m;
}

float MeasuredRadius(const BodyMeasurements& m, LimbSegment s) {
  switch (s) {
    case LimbSegment::kLeftUpperArm:
    case LimbSegment::kRightUpperArm:
      return m.upperArmRadius;
    case LimbSegment::kLeftLowerArm:
    case LimbSegment::kRightLowerArm:
      return m.lowerArmRadius;
    case LimbSegment::kLeftUpperLeg:
    case LimbSegment::kRightUpperLeg:
      return m.upperLegRadius;
    case LimbSegment::kLeftLowerLeg:
    case LimbSegment::kRightLowerLeg:
      return m.lowerLegRadius;
    case LimbSegment::kCount:
      break;
  }
  return 0.0f;
}

Expected<BodySurfaceCalibration> FromMeasurements(const CharacterRig& c, const BodyMeasurements& m,
                                                  const char* source) {
  EGOMAP_RETURN_IF_ERROR(CheckMeasurements(m));
  Expected<RestLandmarks> landmarks = MakeLandmarks(c, m.height);
  if (!landmarks.ok()) return landmarks.status();
  const RestLandmarks& l = *landmarks;
  const BodyShape shape = MakeShape(c, l, m);
  BodySurfaceCalibration out;
  out.source = source;
  for (int s = 0; s < kLimbSegmentCount; ++s)
    out.capsuleRadius[s] = MeasuredRadius(m, static_cast<LimbSegment>(s));
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const TrunkVertexSpec& spec = GetTrunkVertexSpec(v);
    const Ray ray = MakeRay(spec, c, l, shape.headCentre);
    const glm::vec3 hit = ray.originWorld + ray.dirWorld * AnalyticHit(spec, ray, l, shape);
    out.vertexOffsetCanonical[v] = OffsetInAnchor(c, spec.anchor, hit);
  }
  out.effector = internal::EstimateEffectors(c, m);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Skin.

using BoneMask = uint32_t;
constexpr BoneMask Bit(HumanBone b) { return BoneMask(1) << Index(b); }
constexpr BoneMask kTrunkBones = Bit(HumanBone::kHips) | Bit(HumanBone::kSpine) |
                                 Bit(HumanBone::kChest) | Bit(HumanBone::kUpperChest);
constexpr BoneMask kShoulderBones = Bit(HumanBone::kLeftShoulder) | Bit(HumanBone::kRightShoulder);
constexpr BoneMask kUpperLegBones = Bit(HumanBone::kLeftUpperLeg) | Bit(HumanBone::kRightUpperLeg);

// Skin parts a ray may hit: the trunk rings ignore the arms (an A-pose arm lies beside the
// chest), the head ignores everything below the neck, and so on.
BoneMask AllowedOwners(TrunkLevel level) {
  switch (level) {
    case TrunkLevel::kHips:
      return kTrunkBones | kUpperLegBones;
    case TrunkLevel::kBelly:
    case TrunkLevel::kChest:
      return kTrunkBones | kShoulderBones | Bit(HumanBone::kNeck) | kUpperLegBones;
    case TrunkLevel::kLeftShoulder:
      return kTrunkBones | kShoulderBones | Bit(HumanBone::kNeck) | Bit(HumanBone::kLeftUpperArm);
    case TrunkLevel::kRightShoulder:
      return kTrunkBones | kShoulderBones | Bit(HumanBone::kNeck) | Bit(HumanBone::kRightUpperArm);
    case TrunkLevel::kNeck:  // the throat skin is often weighted to the head (jaw)
      return kTrunkBones | kShoulderBones | Bit(HumanBone::kNeck) | Bit(HumanBone::kHead);
    case TrunkLevel::kHead:
      return Bit(HumanBone::kHead) | Bit(HumanBone::kNeck);
  }
  return 0;
}

struct SkinTriangle {
  glm::vec3 a, b, c;
  std::array<BoneMask, 3> owners;  // owner bone of each vertex, as a bit
};

// A ray may hit a triangle when at least two of its vertices belong to allowed bones: rigs blend
// weights at part boundaries (a belly vertex dominated by the thigh), and one vertex of another
// part does not make a triangle foreign.
bool Allowed(const SkinTriangle& t, BoneMask allowed) {
  int count = 0;
  for (BoneMask o : t.owners) count += (o & allowed) != 0;
  return count >= 2;
}

using SkinSample = internal::OwnedPoint;

// Owner of every skeleton joint: the nearest mapped canonical bone at or above it (twist, finger
// and helper joints belong to the bone they hang from). Parents come before children.
std::vector<int> JointOwners(const CharacterRig& c) {
  const int n = c.skeleton.jointCount();
  std::vector<int> mapped(n, -1), owner(n, -1);
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const int j = c.humanoid.joint[b];
    if (j >= 0 && j < n) mapped[j] = b;
  }
  for (int j = 0; j < n; ++j) {
    const int parent = c.skeleton.parents[j];
    owner[j] = mapped[j] >= 0 ? mapped[j] : (parent >= 0 && parent < j ? owner[parent] : -1);
  }
  return owner;
}

float Median(std::vector<float>* values) {
  const size_t mid = values->size() / 2;
  std::nth_element(values->begin(), values->begin() + mid, values->end());
  float m = (*values)[mid];
  if (values->size() % 2 == 0) {
    const float lower = *std::max_element(values->begin(), values->begin() + mid);
    m = 0.5f * (m + lower);
  }
  return m;
}

}  // namespace

Expected<BodySurfaceCalibration> CalibrateFromMeasurements(const CharacterRig& character,
                                                           const BodyMeasurements& measurements) {
  return FromMeasurements(character, measurements, "measurements");
}

Expected<BodySurfaceCalibration> CalibrateFromBones(const CharacterRig& character) {
  if (!(character.height > 0.0f) || !std::isfinite(character.height))
    return Status::Error("calibration from bones: the character's height must be positive (got " +
                         std::to_string(character.height) + ")");
  EGOMAP_RETURN_IF_ERROR(CheckRestPose(character));
  return FromMeasurements(character, EstimateFromBones(character), "bones");
}

namespace {

// The skin in bind pose: every vertex with its owner (dominant weight), and the triangles whose
// three vertices have one. Meshes that cannot be read are skipped with a warning.
struct SkinData {
  std::vector<SkinSample> samples;
  std::vector<SkinTriangle> triangles;
};

void CollectMesh(const CharacterRig& c, const Asset& asset, size_t mi, const std::vector<int>& owners,
                 SkinData* skinData, std::vector<std::string>* warnings) {
  const MeshPrimitive& mesh = asset.meshes[mi];
  const int jointCount = c.skeleton.jointCount();
  const std::string where = "mesh " + std::to_string(mi) + " '" + mesh.name + "'";
  if (mesh.skin >= static_cast<int>(asset.skins.size())) {
    warnings->push_back(where + ": skin index out of range, ignored");
    return;
  }
  const Skin& skin = asset.skins[mesh.skin];
  const size_t n = mesh.positions.size();
  if (mesh.jointIndices.size() != n || mesh.weights.size() != n) {
    warnings->push_back(where + ": joints/weights do not match the positions, ignored");
    return;
  }
  std::vector<int> vertexOwner(n, -1);
  for (size_t v = 0; v < n; ++v) {
    if (!IsFinite(mesh.positions[v])) continue;
    int best = 0;
    for (int k = 1; k < 4; ++k)
      if (mesh.weights[v][k] > mesh.weights[v][best]) best = k;
    if (!(mesh.weights[v][best] > 0.0f)) continue;  // zero weights: not skinned
    const int skinJoint = mesh.jointIndices[v][best];
    if (skinJoint >= static_cast<int>(skin.joints.size())) continue;
    const int joint = skin.joints[skinJoint];
    if (joint < 0 || joint >= jointCount) continue;
    vertexOwner[v] = owners[joint];
    skinData->samples.push_back({mesh.positions[v], owners[joint]});
  }
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const uint32_t ia = mesh.indices[i], ib = mesh.indices[i + 1], ic = mesh.indices[i + 2];
    if (ia >= n || ib >= n || ic >= n) continue;
    if (vertexOwner[ia] < 0 || vertexOwner[ib] < 0 || vertexOwner[ic] < 0) continue;
    skinData->triangles.push_back({mesh.positions[ia],
                                   mesh.positions[ib],
                                   mesh.positions[ic],
                                   {Bit(static_cast<HumanBone>(vertexOwner[ia])),
                                    Bit(static_cast<HumanBone>(vertexOwner[ib])),
                                    Bit(static_cast<HumanBone>(vertexOwner[ic]))}});
  }
}

// Capsule radii: median distance to the axis of the start bone's vertices in the middle of the
// segment (METHOD.md section 2: a robust statistic; the median ignores the joint bulges). A
// radius beyond kMaxRadiusOfHeight of the height is a skin far from its bones: estimated.
void FitCapsuleRadii(const CharacterRig& c, const std::vector<SkinSample>& samples,
                     const BodyMeasurements& estimate, BodySurfaceCalibration* out) {
  std::vector<float> distances;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const LimbSegment segment = static_cast<LimbSegment>(s);
    const HumanBone startBone = SegmentStartBone(segment);
    const glm::vec3 a = Pos(c, startBone), b = Pos(c, SegmentEndBone(segment));
    const glm::vec3 axis = b - a;
    const float len2 = glm::dot(axis, axis);
    // Middle of the segment, start bone's vertices; a low-poly limb whose only vertex rings sit
    // at the joints gets the whole segment and the end bone's vertices too (said in a warning).
    const auto collect = [&](float tMin, float tMax, bool withEndBone) {
      distances.clear();
      if (!(len2 > 1e-10f)) return;
      const int endBone = Index(SegmentEndBone(segment));
      for (const SkinSample& sample : samples) {
        if (sample.owner != Index(startBone) && !(withEndBone && sample.owner == endBone)) continue;
        const float t = glm::dot(sample.positionWorld - a, axis) / len2;
        if (t < tMin || t > tMax) continue;
        distances.push_back(glm::length(sample.positionWorld - (a + t * axis)));
      }
    };
    collect(kAxialMin, kAxialMax, false);
    if (distances.size() < kMinRadiusSamples) {
      collect(0.0f, 1.0f, true);
      if (distances.size() >= kMinRadiusSamples)
        out->warnings.push_back(std::string("capsule ") + LimbSegmentName(segment) +
                                ": few skin vertices mid-segment, radius from the joint rings");
    }
    const float median = distances.size() >= kMinRadiusSamples ? Median(&distances) : 0.0f;
    if (median > 0.0f && median <= kMaxRadiusOfHeight * c.height) {
      out->capsuleRadius[s] = median;
    } else {
      out->capsuleRadius[s] = MeasuredRadius(estimate, segment);
      out->warnings.push_back(
          std::string("capsule ") + LimbSegmentName(segment) + ": " +
          (median > 0.0f ? "the skin is " + std::to_string(median) + " m from the bone axis"
                         : "only " + std::to_string(distances.size()) +
                               " skin vertices around the segment") +
          ", radius estimated from height");
    }
  }
}

// The analytic fallback of the skin calibration shares the skin radii (left/right means).
void ShareSkinRadii(const BodySurfaceCalibration& out, BodyMeasurements* estimate) {
  const auto mean = [&out](LimbSegment l, LimbSegment r) {
    return 0.5f * (out.capsuleRadius[Index(l)] + out.capsuleRadius[Index(r)]);
  };
  estimate->upperArmRadius = mean(LimbSegment::kLeftUpperArm, LimbSegment::kRightUpperArm);
  estimate->upperLegRadius = mean(LimbSegment::kLeftUpperLeg, LimbSegment::kRightUpperLeg);
}

// Head centre from the head's skin: the middle of its extent along each body axis (at least 20
// vertices, else the analytic centre with a warning).
glm::vec3 FitHeadCentre(const std::vector<SkinSample>& samples, const RestLandmarks& l,
                        const BodyShape& shape, float height, std::vector<std::string>* warnings) {
  glm::vec3 headMin(std::numeric_limits<float>::max()), headMax(-std::numeric_limits<float>::max());
  size_t headCount = 0;
  for (const SkinSample& sample : samples) {
    if (sample.owner != Index(HumanBone::kHead)) continue;
    const glm::vec3 p = l.frame.ToBody(sample.positionWorld);
    headMin = glm::min(headMin, p);
    headMax = glm::max(headMax, p);
    ++headCount;
  }
  if (headCount < 20) {
    warnings->push_back("head: " + std::to_string(headCount) +
                        " skin vertices on the head, head centre estimated from height");
    return shape.headCentre;
  }
  const glm::vec3 centre = l.frame.ToWorld(0.5f * (headMin + headMax));
  // A head skin far from the analytic head is a skin far from its bones.
  const float off = glm::length(centre - shape.headCentre);
  if (off <= kMaxHeadOffsetOfHeight * height) return centre;
  warnings->push_back("head: the head skin is " + std::to_string(off) +
                      " m from the skeleton's head, head centre estimated from height");
  return shape.headCentre;
}

// Trunk/head vertices: outermost hit of each ray with the allowed skin (docs/body-surface.md).
void PlaceTrunkVertices(const CharacterRig& c, const std::vector<SkinTriangle>& triangles,
                        const RestLandmarks& l, const BodyShape& shape,
                        const glm::vec3& headCentre, BodySurfaceCalibration* out) {
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const TrunkVertexSpec& spec = GetTrunkVertexSpec(v);
    const Ray ray = MakeRay(spec, c, l, headCentre);
    // The analytic head keeps its own centre; the ray starts at the skin's.
    float analytic = AnalyticHit(spec, ray, l, shape);
    if (!(analytic > 0.0f)) analytic = 0.5f * shape.headSize;
    // Outermost hit, but not absurdly far (a cape, a raised prop): a bound from the estimate,
    // generous enough for a big belly or a big head.
    const float limit = std::max(kMaxHitOfEstimate * analytic, kMaxHitOfHeight * c.height);
    const BoneMask allowed = AllowedOwners(spec.level);
    // Outermost hit (clothes over a body, never the teeth or the eyes), except on the neck, where
    // the innermost is the skin and farther hits are hair, collars or a beard.
    const bool innermost = spec.level == TrunkLevel::kNeck;
    float best = -1.0f;
    for (const SkinTriangle& tri : triangles) {
      if (!Allowed(tri, allowed)) continue;
      float t = 0.0f;
      if (!IntersectRayTriangle(ray.originWorld, ray.dirWorld, tri.a, tri.b, tri.c, &t) ||
          !(t > 0.0f) || t > limit)
        continue;
      if (best < 0.0f || (innermost ? t < best : t > best)) best = t;
    }
    if (best <= 0.0f) {
      best = analytic;
      out->warnings.push_back(std::string("trunk vertex ") + spec.name +
                              ": the ray missed the skin, measurement estimate used");
    }
    out->vertexOffsetCanonical[v] =
        OffsetInAnchor(c, spec.anchor, ray.originWorld + ray.dirWorld * best);
  }
}

// Smooth 0..1 ramp from `lo` to `hi` (a weight that fades instead of switching).
float Ramp(float x, float lo, float hi) {
  const float t = std::clamp((x - lo) / (hi - lo), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// The faces of the crude mesh onto the skin (docs/body-surface.md "Faces on the skin"): the rays
// put the vertices on the skin and the faces between them cut inside a round belly or head by
// centimetres. Each pass moves every vertex along its ray by the barycentric-weighted mean signed
// distance of the trunk/head skin vertices near the triangles it is a corner of. Every weight is
// continuous in the positions (the triangles within a band of the nearest share a skin vertex,
// the cut-offs fade), so the fit scales with the body to float precision: a hard nearest-triangle
// pick or a hard cut-off flipped by float noise on a scaled copy of the same skin.
void FitFaces(const CharacterRig& c, const std::vector<SkinSample>& samples,
              const RestLandmarks& l, const glm::vec3& headCentre, BodySurfaceCalibration* out) {
  constexpr BoneMask kBody = kTrunkBones | kShoulderBones | Bit(HumanBone::kNeck) |
                             Bit(HumanBone::kHead);
  const TrunkTopology& topology = GetTrunkTopology();
  const float H = c.height;
  const float band = kFaceShareBandOfHeight * H;
  for (int pass = 0; pass < kFacePasses; ++pass) {
    PosedSurface posed;
    PoseBodySurface(*out, c.restPose, &posed);
    const float bottom = glm::dot(posed.verticesWorld[0], c.upWorld);
    std::array<float, kTrunkVertexCount> sum{}, weight{};
    std::array<TrianglePoint, kTrunkTriangleCount> nearest;
    std::array<float, kTrunkTriangleCount> distance;
    for (const SkinSample& s : samples) {
      if (s.owner < 0 || (Bit(static_cast<HumanBone>(s.owner)) & kBody) == 0) continue;
      const float above = Ramp(glm::dot(s.positionWorld, c.upWorld) - bottom, 0.0f, band);
      if (!(above > 0.0f)) continue;
      float best = 3.4e38f;
      for (int t = 0; t < kTrunkTriangleCount; ++t) {
        const SurfaceTriangle& tri = posed.triangles[t];
        distance[t] = 3.4e38f;
        if (!(tri.area > 0.0f)) continue;
        nearest[t] = ClosestPointOnTriangle(s.positionWorld, tri.aWorld, tri.bWorld, tri.cWorld);
        distance[t] = glm::length(s.positionWorld - nearest[t].point);
        best = std::min(best, distance[t]);
      }
      const float near = above * (1.0f - Ramp(best, kFaceFitFadeOfHeight * H,
                                               kMaxFaceFitOfHeight * H));
      if (!(near > 0.0f)) continue;
      // Triangles within `band` of the nearest share the sample, the nearest most.
      float total = 0.0f;
      std::array<float, kTrunkTriangleCount> share;
      for (int t = 0; t < kTrunkTriangleCount; ++t) {
        share[t] = distance[t] < best + band ? 1.0f - Ramp(distance[t] - best, 0.0f, band) : 0.0f;
        total += share[t];
      }
      if (!(total > 0.0f)) continue;
      for (int t = 0; t < kTrunkTriangleCount; ++t) {
        if (!(share[t] > 0.0f)) continue;
        const SurfaceTriangle& tri = posed.triangles[t];
        const float d = distance[t];
        const float signedDistance =
            glm::dot(tri.normalWorld, s.positionWorld - nearest[t].point) >= 0.0f ? d : -d;
        const float w = near * share[t] / total;
        for (int k = 0; k < 3; ++k) {
          const int v = topology.triangles[t][k];
          sum[v] += w * nearest[t].barycentric[k] * signedDistance;
          weight[v] += w * nearest[t].barycentric[k];
        }
      }
    }
    // Left and right vertices move by the mean of the pair, so a symmetric skin keeps a
    // symmetric mesh; a vertex with little skin near it moves less, fading to not at all.
    std::array<float, kTrunkVertexCount> shifts{};
    for (int v = 0; v < kTrunkVertexCount; ++v)
      shifts[v] = weight[v] > 0.0f ? sum[v] / weight[v] : 0.0f;
    for (int v = 0; v < kTrunkVertexCount; ++v) {
      const int m = MirroredTrunkVertex(v);
      const float trust = Ramp(std::min(weight[v], weight[m]), 0.5f * kMinFaceFitWeight,
                               1.5f * kMinFaceFitWeight);
      if (!(trust > 0.0f)) continue;
      const TrunkVertexSpec& spec = GetTrunkVertexSpec(v);
      const Ray ray = MakeRay(spec, c, l, headCentre);
      const float shift = trust * std::clamp(0.5f * (shifts[v] + shifts[m]),
                                             -kMaxFaceShiftOfHeight * H, kMaxFaceShiftOfHeight * H);
      out->vertexOffsetCanonical[v] =
          OffsetInAnchor(c, spec.anchor, posed.verticesWorld[v] + ray.dirWorld * shift);
    }
  }
}

}  // namespace

Expected<BodySurfaceCalibration> CalibrateFromSkin(const CharacterRig& character, const Asset& asset) {
  const CharacterRig& c = character;
  const int jointCount = c.skeleton.jointCount();
  if (static_cast<int>(c.skeleton.parents.size()) != jointCount)
    return Status::Error("calibration from skin: the character's skeleton is inconsistent");
  if (asset.skeleton.jointCount() != jointCount)
    return Status::Error("calibration from skin: the asset has " +
                         std::to_string(asset.skeleton.jointCount()) +
                         " joints but the character " + std::to_string(jointCount));
  if (!(c.height > 0.0f) || !std::isfinite(c.height))
    return Status::Error("calibration from skin: the character's height must be positive");
  EGOMAP_RETURN_IF_ERROR(CheckRestPose(c));

  BodySurfaceCalibration out;
  out.source = "skin";
  const std::vector<int> owners = JointOwners(c);
  SkinData skin;
  for (size_t mi = 0; mi < asset.meshes.size(); ++mi)
    if (asset.meshes[mi].skin >= 0) CollectMesh(c, asset, mi, owners, &skin, &out.warnings);
  if (skin.samples.empty())
    return Status::Error("calibration from skin: no skinned vertex weighted to the humanoid");

  BodyMeasurements estimate = EstimateFromBones(c);
  FitCapsuleRadii(c, skin.samples, estimate, &out);
  ShareSkinRadii(out, &estimate);
  Expected<RestLandmarks> landmarks = MakeLandmarks(c, c.height);
  if (!landmarks.ok()) return landmarks.status();
  const RestLandmarks& l = *landmarks;
  BodyShape shape = MakeShape(c, l, estimate);
  shape.leftShoulderRadius = out.capsuleRadius[Index(LimbSegment::kLeftUpperArm)];
  shape.rightShoulderRadius = out.capsuleRadius[Index(LimbSegment::kRightUpperArm)];
  const glm::vec3 headCentre = FitHeadCentre(skin.samples, l, shape, c.height, &out.warnings);
  PlaceTrunkVertices(c, skin.triangles, l, shape, headCentre, &out);
  // The effectors' rings take the skin's lower limb radii.
  BodyMeasurements effectorSizes = estimate;
  effectorSizes.lowerArmRadius = 0.5f * (out.capsuleRadius[Index(LimbSegment::kLeftLowerArm)] +
                                         out.capsuleRadius[Index(LimbSegment::kRightLowerArm)]);
  effectorSizes.lowerLegRadius = 0.5f * (out.capsuleRadius[Index(LimbSegment::kLeftLowerLeg)] +
                                         out.capsuleRadius[Index(LimbSegment::kRightLowerLeg)]);
  out.effector = internal::FitEffectorsToSkin(c, skin.samples, effectorSizes, &out.effectorWarnings);
  return out;
}

namespace {

// Points on the analytic body of the measurement calibration, as dense as a skin: the trunk's
// elliptic rings from the hips level to the chest level (half-axes and centre interpolated
// between the levels the rays use), the neck's cylinder and the head's ellipsoid. FitFaces on
// them moves the analytic vertices as it moves a skin's (the faces' chords inside the rings), so
// a bone- or measurement-estimated body and a skinned one have their faces on their bodies alike.
std::vector<SkinSample> AnalyticBodySamples(const CharacterRig& c, const RestLandmarks& l,
                                            const BodyShape& s) {
  std::vector<SkinSample> out;
  const float span = l.shoulderHeight - l.hipHeight;
  struct Level {
    float height, halfWidth, halfDepth;
  };
  const std::array<Level, 3> levels = {
      Level{l.hipHeight + kHipsLevel * span, s.hipsHalfWidth, s.hipsHalfDepth},
      Level{l.hipHeight + kBellyLevel * span, s.bellyHalfWidth, s.bellyHalfDepth},
      Level{l.hipHeight + kChestLevel * span, s.chestHalfWidth, s.chestHalfDepth}};
  const int owner = Index(HumanBone::kSpine);
  for (int i = 0; i <= kAnalyticRows; ++i) {
    const float h = glm::mix(levels[0].height, levels[2].height, i / float(kAnalyticRows));
    const int k = h <= levels[1].height ? 0 : 1;
    const float t = std::clamp((h - levels[k].height) / (levels[k + 1].height - levels[k].height),
                               0.0f, 1.0f);
    const float halfWidth = glm::mix(levels[k].halfWidth, levels[k + 1].halfWidth, t);
    const float halfDepth = glm::mix(levels[k].halfDepth, levels[k + 1].halfDepth, t);
    const glm::vec3 centre =
        TrunkAxisAt(l, h) + l.frame.forward * (kTrunkForwardShift * 2.0f * halfDepth);
    for (int a = 0; a < kAnalyticColumns; ++a) {
      const float angle = 2.0f * glm::pi<float>() * a / kAnalyticColumns;
      out.push_back({centre + l.frame.ToWorld({halfWidth * std::cos(angle), 0.0f,
                                               halfDepth * std::sin(angle)}),
                     owner});
    }
  }
  // The neck and the head overlap: only the points of each outside the other are on the body.
  const glm::vec3 neck = Pos(c, HumanBone::kNeck), head = Pos(c, HumanBone::kHead);
  const auto insideHead = [&](const glm::vec3& p) {
    const glm::vec3 q = l.frame.ToBody(p - s.headCentre) / s.headSemiAxesBody;
    return glm::dot(q, q) < 1.0f;
  };
  const auto insideNeck = [&](const glm::vec3& p) {
    const float h = glm::dot(p - neck, l.frame.up), top = glm::dot(head - neck, l.frame.up);
    if (!(h >= 0.0f && h <= top)) return false;
    const glm::vec3 axis = glm::mix(neck, head, top > 0.0f ? h / top : 0.0f);
    const glm::vec3 off = p - axis - l.frame.up * glm::dot(p - axis, l.frame.up);
    return glm::length(off) < s.neckRadius;
  };
  for (int i = 0; i <= kAnalyticRows / 4; ++i) {
    const glm::vec3 centre = glm::mix(neck, head, i / float(kAnalyticRows / 4));
    for (int a = 0; a < kAnalyticColumns; ++a) {
      const float angle = 2.0f * glm::pi<float>() * a / kAnalyticColumns;
      const glm::vec3 p = centre + l.frame.ToWorld({s.neckRadius * std::cos(angle), 0.0f,
                                                    s.neckRadius * std::sin(angle)});
      if (!insideHead(p)) out.push_back({p, Index(HumanBone::kNeck)});
    }
  }
  for (int i = 1; i < kAnalyticRows; ++i) {
    const float polar = glm::pi<float>() * i / kAnalyticRows;
    for (int a = 0; a < kAnalyticColumns; ++a) {
      const float angle = 2.0f * glm::pi<float>() * a / kAnalyticColumns;
      const glm::vec3 unit(std::sin(polar) * std::cos(angle), std::cos(polar),
                           std::sin(polar) * std::sin(angle));
      const glm::vec3 p = s.headCentre + l.frame.ToWorld(unit * s.headSemiAxesBody);
      if (!insideNeck(p)) out.push_back({p, Index(HumanBone::kHead)});
    }
  }
  return out;
}

}  // namespace

Status FitTrunkFacesToBody(const CharacterRig& character, const BodyMeasurements* measurements,
                           BodySurfaceCalibration* calibration) {
  const CharacterRig& c = character;
  const BodyMeasurements m = measurements ? *measurements : EstimateFromBones(c);
  EGOMAP_RETURN_IF_ERROR(CheckMeasurements(m));
  Expected<RestLandmarks> landmarks = MakeLandmarks(c, m.height);
  if (!landmarks.ok()) return landmarks.status();
  const BodyShape shape = MakeShape(c, *landmarks, m);
  FitFaces(c, AnalyticBodySamples(c, *landmarks, shape), *landmarks, shape.headCentre,
           calibration);
  return Status::Ok();
}

Status FitTrunkFacesToSkin(const CharacterRig& character, const Asset& asset,
                           BodySurfaceCalibration* calibration) {
  const CharacterRig& c = character;
  if (asset.skeleton.jointCount() != c.skeleton.jointCount() ||
      static_cast<int>(c.skeleton.parents.size()) != c.skeleton.jointCount())
    return Status::Error("trunk face fit: the asset's skeleton is not the character's");
  if (!(c.height > 0.0f) || !std::isfinite(c.height))
    return Status::Error("trunk face fit: the character's height must be positive");
  EGOMAP_RETURN_IF_ERROR(CheckRestPose(c));
  const std::vector<int> owners = JointOwners(c);
  SkinData skin;
  std::vector<std::string> ignored;  // CalibrateFromSkin reported them
  for (size_t mi = 0; mi < asset.meshes.size(); ++mi)
    if (asset.meshes[mi].skin >= 0) CollectMesh(c, asset, mi, owners, &skin, &ignored);
  Expected<RestLandmarks> landmarks = MakeLandmarks(c, c.height);
  if (!landmarks.ok()) return landmarks.status();
  // The rays' head centre: the skin's (as CalibrateFromSkin found it), the vertices' own middle.
  PosedSurface posed;
  PoseBodySurface(*calibration, c.restPose, &posed);
  const glm::vec3 headCentre =
      0.5f * (posed.verticesWorld[FindTrunkVertex("leftEar")] +
              posed.verticesWorld[FindTrunkVertex("rightEar")]);
  FitFaces(c, skin.samples, *landmarks, headCentre, calibration);
  return Status::Ok();
}

}  // namespace egomap
