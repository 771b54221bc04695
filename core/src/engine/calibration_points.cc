// Calibration from a performer's touched surface points (the rltonoli format, measurements.h
// SurfacePoints; docs/body-surface.md "From touched surface points"): the bones estimate, with the
// measured limb radii and the trunk/head vertices that a touched point names.
#include <algorithm>
#include <array>
#include <string>
#include <utility>

#include "engine/calibration.h"

namespace egomap {
namespace {

// The calibration moved every point this far toward the touching hand (SOURCES.md section 4).
constexpr float kHandThicknessMetres = 0.035f;

// Entries of the file, in its fixed order (SOURCES.md section 4).
enum Entry : int {
  kChestRight = 0, kChestLeft, kAbdomenRight, kAbdomenLeft, kHipRight, kHipLeft, kThighRight,
  kThighLeft, kShinRight, kShinLeft, kAbdomenUp, kArmRight, kForeRight, kArmLeft, kForeLeft,
  kHeadRight, kHeadLeft, kEarRight, kEarLeft, kChinRight, kChinLeft, kCheekRight, kCheekLeft,
  kMouth, kForeHead, kBackHeadRight, kBackHeadLeft, kBackHead, kLoinRight, kLoinLeft, kLoinUp,
};

// Our trunk/head vertex <- the mean of these touched points (-1 ends a list). The vertices with
// no touched counterpart (the hip sides and back, the chest back, shoulders, neck, head top)
// keep the bones estimate. headRight/headLeft (the temples) and backHeadRight/Left have no
// vertex of ours.
struct VertexSource {
  const char* vertex;
  int entries[3];
};
constexpr VertexSource kVertexSources[] = {
    {"hipFront", {kHipRight, kHipLeft, -1}},
    {"navel", {kAbdomenUp, -1, -1}},
    {"leftBellyFront", {kAbdomenLeft, -1, -1}},
    {"rightBellyFront", {kAbdomenRight, -1, -1}},
    {"leftBellyBack", {kLoinLeft, -1, -1}},
    {"rightBellyBack", {kLoinRight, -1, -1}},
    {"lowerBack", {kLoinUp, -1, -1}},
    {"leftChestFront", {kChestLeft, -1, -1}},
    {"rightChestFront", {kChestRight, -1, -1}},
    {"chin", {kChinRight, kChinLeft, -1}},
    {"mouth", {kMouth, -1, -1}},
    {"forehead", {kForeHead, -1, -1}},
    {"backHead", {kBackHead, -1, -1}},
    {"leftCheek", {kCheekLeft, -1, -1}},
    {"rightCheek", {kCheekRight, -1, -1}},
    {"leftEar", {kEarLeft, -1, -1}},
    {"rightEar", {kEarRight, -1, -1}},
};

int VertexIndex(const char* name) {
  const TrunkTopology& topology = GetTrunkTopology();
  for (int v = 0; v < kTrunkVertexCount; ++v)
    if (std::string(topology.vertexName[v]) == name) return v;
  return -1;
}

// A touched point at rest, taken a hand's thickness in toward its anchor bone's axis: the point
// minus the anchor joint, without its component along the bone, is the outward direction.
glm::vec3 PointOnSkin(const CharacterRig& c, const glm::vec3& pointWorld, HumanBone anchor) {
  const int b = Index(anchor);
  const glm::vec3 axis = c.restPose.rotationWorld[b] * glm::vec3(0, 1, 0);
  glm::vec3 out = pointWorld - c.restPose.positionWorld[b];
  out -= glm::dot(out, axis) * axis;
  const float length = glm::length(out);
  if (!(length > kHandThicknessMetres)) return pointWorld;  // keep a point too near the axis
  return pointWorld - (kHandThicknessMetres / length) * out;
}

}  // namespace

Expected<BodySurfaceCalibration> CalibrateFromSurfacePoints(const CharacterRig& character,
                                                            const SurfacePoints& points,
                                                            float metresPerUnit) {
  if (!(metresPerUnit > 0.0f))
    return Status::Error("surface points: the units must be positive metres per unit");
  Expected<BodySurfaceCalibration> estimate = CalibrateFromBones(character);
  if (!estimate.ok()) return estimate.status();
  BodySurfaceCalibration out = std::move(*estimate);
  // Each entry's world position at rest (points) and the joints they ride on.
  std::array<glm::vec3, kSurfacePointCount> pointWorld{};
  for (int e = 0; e < kSurfacePointCount; ++e) {
    const SurfacePoint& p = points.entries[e];
    if (p.limb) continue;
    const int joint = character.skeleton.FindJoint(p.joint);
    if (joint < 0)
      return Status::Error(std::string("surface points: ") + p.name + " rides on '" +
                           p.joint + "', which the skeleton does not have");
    pointWorld[e] = glm::vec3(character.restGlobal[joint] *
                              glm::vec4(p.offsetJoint * metresPerUnit, 1.0f));
  }
  // Limb radii: the smaller of each pair, as the format's own reader does (a one-sided outlier,
  // such as the 53.6 cm forearm of one file, cannot win).
  const auto radius = [&](int a, int b) {
    return std::min(points.entries[a].radius, points.entries[b].radius) * metresPerUnit;
  };
  const float upperArm = radius(kArmLeft, kArmRight), lowerArm = radius(kForeLeft, kForeRight);
  const float upperLeg = radius(kThighLeft, kThighRight), lowerLeg = radius(kShinLeft, kShinRight);
  using S = LimbSegment;
  for (S s : {S::kLeftUpperArm, S::kRightUpperArm}) out.capsuleRadius[Index(s)] = upperArm;
  for (S s : {S::kLeftLowerArm, S::kRightLowerArm}) out.capsuleRadius[Index(s)] = lowerArm;
  for (S s : {S::kLeftUpperLeg, S::kRightUpperLeg}) out.capsuleRadius[Index(s)] = upperLeg;
  for (S s : {S::kLeftLowerLeg, S::kRightLowerLeg}) out.capsuleRadius[Index(s)] = lowerLeg;
  // Trunk/head vertices: the mean of their touched points, on the skin, on our anchor bone.
  const TrunkTopology& topology = GetTrunkTopology();
  for (const VertexSource& source : kVertexSources) {
    const int v = VertexIndex(source.vertex);
    if (v < 0) return Status::Error(std::string("surface points: no vertex '") + source.vertex + "'");
    const HumanBone anchor = topology.vertexAnchor[v];
    glm::vec3 sum(0.0f);
    int count = 0;
    for (int e : source.entries) {
      if (e < 0) break;
      sum += PointOnSkin(character, pointWorld[e], anchor);
      ++count;
    }
    out.vertexOffsetCanonical[v] = internal::OffsetInAnchor(character, anchor, sum / float(count));
  }
  out.source = "surface points";
  return out;
}

}  // namespace egomap
