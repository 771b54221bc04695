// Trunk clearance of the upper arms (trunk_clearance.h, docs/choices.md "Trunk clearance"),
// against hand-computed planes and bounds.
#include "engine/trunk_clearance.h"

#include <gtest/gtest.h>

#include <cmath>

#include "egocentric_test_pose.h"
#include "engine/limb_ik.h"
#include "test_util.h"

namespace egomap {
namespace {

// Every triangle degenerate far away except one chest plane z = 0.1 facing +Z (element 5); the
// left upper arm from the shoulder (0.2, 1.4, 0) to the elbow (0, 1.3, 0.3): midpoint
// (0.1, 1.35, 0.15), 0.05 in front of the plane, its forearm hanging from the elbow. The right
// arm hangs far to the side.
PosedSurface ChestSurface(float leftArmRadius) {
  PosedSurface s{};
  const glm::vec3 far(0, -10, 0);
  for (auto& t : s.triangles) t = test::MakeSurfaceTriangle(far, far, far);
  s.triangles[5] = test::MakeSurfaceTriangle({-1, 0, 0.1f}, {1, 0, 0.1f}, {0, 2, 0.1f});
  for (auto& v : s.verticesWorld) v = far;
  for (int i = 0; i < kLimbSegmentCount; ++i) {
    SurfaceCapsule& c = s.capsules[i];
    c.startWorld = {-2.0f, 1.4f, 0};
    c.endWorld = {-2.0f, 1.0f, 0};
    c.radius = 0.04f;
    c.frameWorld = glm::quat(1, 0, 0, 0);
    c.length = glm::length(c.endWorld - c.startWorld);
  }
  SurfaceCapsule& left = s.capsules[Index(LimbSegment::kLeftUpperArm)];
  left.startWorld = {0.2f, 1.4f, 0};
  left.endWorld = {0, 1.3f, 0.3f};
  left.radius = leftArmRadius;
  left.length = glm::length(left.endWorld - left.startWorld);
  // Its forearm hangs from the elbow, far from the right forearm (which would count as crossing).
  SurfaceCapsule& leftLower = s.capsules[Index(LimbSegment::kLeftLowerArm)];
  leftLower.startWorld = left.endWorld;
  leftLower.endWorld = left.endWorld + glm::vec3(0, -0.25f, 0.05f);
  leftLower.length = glm::length(leftLower.endWorld - leftLower.startWorld);
  return s;
}

Status RunClearance(const PosedSurface& source, const PosedSurface& target, float hs, float ht,
                    TrunkClearances* out) {
  ComputeTrunkClearance stage;
  stage.sourceSurface = &source;
  stage.targetSurface = &target;
  stage.sourceHeight = hs;
  stage.targetHeight = ht;
  stage.output = out;
  return stage.Run();
}

// Source gap 0.05 - 0.04 = 0.01 (active below 0.05 * 1.75). Target radius 0.06: the midpoint's
// sphere must clear the plane, n . m >= 0.1 + 0.06, i.e. n . elbow >= 2 * 0.16 - n . shoulder =
// 0.32.
TEST(TrunkClearance, ElbowBoundKeepsTheMidpointSphereOutside) {
  TrunkClearances out;
  ASSERT_OK(RunClearance(ChestSurface(0.04f), ChestSurface(0.06f), 1.75f, 1.2f, &out));
  const TrunkClearance& left = out.arms[0];
  EXPECT_TRUE(left.active);
  EXPECT_EQ(left.triangle, 5);
  EXPECT_NEAR(left.sourceGap, 0.01f, 1e-6f);
  EXPECT_NEAR(left.normalWorld.z, 1.0f, 1e-6f);
  EXPECT_NEAR(left.elbowBound, 0.32f, 1e-6f);
  EXPECT_NEAR(left.preferenceBound, 0.32f, 1e-6f);  // no other forearm near: the same bound
  EXPECT_FALSE(out.arms[1].active);  // the right arm is far beside (and behind) the chest plane
  EXPECT_NEAR(out.arms[1].sourceGap, -0.1f - 0.04f, 1e-6f);  // (-2, 1.2, 0): 0.1 behind z = 0.1
}

// A source arm already 0.02 inside (radius 0.07): the target may sink as deep, scaled by the
// height ratio: n . m >= 0.1 + 0.06 - 0.02 * 1.2 / 1.75.
TEST(TrunkClearance, SourceDepthIsAllowedScaled) {
  TrunkClearances out;
  ASSERT_OK(RunClearance(ChestSurface(0.07f), ChestSurface(0.06f), 1.75f, 1.2f, &out));
  EXPECT_NEAR(out.arms[0].sourceGap, -0.02f, 1e-6f);
  EXPECT_NEAR(out.arms[0].elbowBound, 2.0f * (0.16f - 0.02f * 1.2f / 1.75f), 1e-6f);
}

// The elbow's own sphere is bounded by the same plane: a shoulder far in front (z 0.3) and the
// elbow back on the plane (z 0.1). Source radius 0.09: midpoint gap 0.2 - 0.1 - 0.09 = 0.01
// (full weight), elbow gap 0 - 0.09. Target radius 0.06: the midpoint asks n . elbow >=
// 2 (0.1 + 0.06) - 0.3 = 0.02 only; the elbow sphere asks n . elbow >= 0.1 + 0.06 - 0.09 *
// 1.2 / 1.75, which binds.
TEST(TrunkClearance, ElbowSphereIsBoundedToo) {
  auto reach = [](PosedSurface s) {
    SurfaceCapsule& upper = s.capsules[Index(LimbSegment::kLeftUpperArm)];
    upper.startWorld = {0.2f, 1.4f, 0.3f};
    upper.endWorld = {0, 1.3f, 0.1f};
    upper.length = glm::length(upper.endWorld - upper.startWorld);
    SurfaceCapsule& lower = s.capsules[Index(LimbSegment::kLeftLowerArm)];
    lower.startWorld = upper.endWorld;
    lower.endWorld = upper.endWorld + glm::vec3(0, -0.25f, 0.05f);
    lower.length = glm::length(lower.endWorld - lower.startWorld);
    return s;
  };
  TrunkClearances out;
  ASSERT_OK(
      RunClearance(reach(ChestSurface(0.09f)), reach(ChestSurface(0.06f)), 1.75f, 1.2f, &out));
  const TrunkClearance& left = out.arms[0];
  ASSERT_TRUE(left.active);
  EXPECT_NEAR(left.weight, 1.0f, 1e-6f);
  EXPECT_NEAR(left.sourceGap, 0.01f, 1e-6f);
  EXPECT_NEAR(left.sourceElbowGap, -0.09f, 1e-6f);
  EXPECT_NEAR(left.elbowBound, 0.16f - 0.09f * 1.2f / 1.75f, 1e-6f);
}

// Far from the trunk (gap above 5 % of the source height) nothing is constrained.
TEST(TrunkClearance, FarArmIsInactive) {
  PosedSurface source = ChestSurface(0.04f);
  SurfaceCapsule& left = source.capsules[Index(LimbSegment::kLeftUpperArm)];
  left.startWorld += glm::vec3(0, 0, 0.2f);
  left.endWorld += glm::vec3(0, 0, 0.2f);
  TrunkClearances out;
  ASSERT_OK(RunClearance(source, ChestSurface(0.04f), 1.75f, 1.75f, &out));
  EXPECT_FALSE(out.arms[0].active);
  EXPECT_NEAR(out.arms[0].sourceGap, 0.21f, 1e-6f);
}

// The bound as the retargeter hands it to the IK: the elbow target pushed onto it and the
// preferred swivel bounded by it (hasMidPreferenceBound, docs/choices.md "Trunk clearance").
// Target radius 0.02: n . elbow >= 2 (0.1 + 0.02) - 0 = 0.24. Without the clearance the elbow
// sinks below it; with it the elbow is out and the hand still on its target.
TEST(TrunkClearance, TheIkKeepsTheElbowOutOfTheBound) {
  TrunkClearances out;
  ASSERT_OK(RunClearance(ChestSurface(0.04f), ChestSurface(0.02f), 1.75f, 1.2f, &out));
  const TrunkClearance& c = out.arms[0];
  ASSERT_NEAR(c.elbowBound, 0.24f, 1e-6f);
  ASSERT_NEAR(c.preferenceBound, c.elbowBound, 1e-6f);  // no other forearm near
  LimbIkProblem p;
  p.rootWorld = {0.2f, 1.4f, 0};
  p.midWorld = {0.2f, 1.1f, 0};
  p.endWorld = {0.2f, 0.85f, 0};
  p.upperRotationWorld = FrameFromAxes(p.midWorld - p.rootWorld, {0, 0, 1});
  p.lowerRotationWorld = FrameFromAxes(p.endWorld - p.midWorld, {0, 0, 1});
  p.endRotationWorld = p.lowerRotationWorld;
  p.endTargetWorld = {-0.1f, 1.2f, 0.2f};  // across the chest
  p.midTargetWorld = {0.1f, 1.2f, 0.12f};  // an elbow that would sink the upper arm
  LimbIkSolution free;
  ASSERT_OK((SolveLimbIk{&p, &free}.Run()));
  EXPECT_LT(glm::dot(c.normalWorld, free.midWorld), c.elbowBound - 0.01f);
  const float depth = c.elbowBound - glm::dot(c.normalWorld, p.midTargetWorld);
  ASSERT_GT(depth, 0.0f);
  p.midTargetWorld += depth * c.normalWorld;
  p.hasMidPreferenceBound = true;
  p.midPreferenceNormal = c.normalWorld;
  p.midPreferenceBound = c.preferenceBound;
  LimbIkSolution s;
  ASSERT_OK((SolveLimbIk{&p, &s}.Run()));
  // Out of the bound (the reachable elbow nearest the pushed target ends 3 mm past it), not on
  // it as with the old half-space: what the clearance promises is the side.
  EXPECT_GE(glm::dot(c.normalWorld, s.midWorld), c.elbowBound - 1e-5f);
  EXPECT_LT(glm::dot(c.normalWorld, s.midWorld), c.elbowBound + 0.01f);
  EXPECT_NEAR(glm::length(s.endWorld - p.endTargetWorld), 0.0f, 1e-5f);
  EXPECT_TRUE(s.constraintsSatisfied);
}

TEST(TrunkClearanceValidate, EachBadField) {
  const PosedSurface surface = ChestSurface(0.04f);
  TrunkClearances out;
  auto expect = [](const ComputeTrunkClearance& stage, const char* fragment) {
    const Status s = stage.Validate();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
  };
  ComputeTrunkClearance ok{&surface, &surface, 1.75f, 1.2f, 0.05f, &out};
  EXPECT_TRUE(ok.Validate().ok());
  ComputeTrunkClearance bad = ok;
  bad.sourceSurface = nullptr;
  expect(bad, "sourceSurface is null");
  bad = ok;
  bad.targetSurface = nullptr;
  expect(bad, "targetSurface is null");
  bad = ok;
  bad.output = nullptr;
  expect(bad, "output is null");
  bad = ok;
  bad.sourceHeight = 0.0f;
  expect(bad, "sourceHeight must be positive");
  bad = ok;
  bad.targetHeight = std::nanf("");
  expect(bad, "targetHeight must be positive");
  bad = ok;
  bad.activationGap = -1.0f;
  expect(bad, "activationGap must be finite");
  PosedSurface broken = surface;
  broken.capsules[0].radius = std::nanf("");
  bad = ok;
  bad.targetSurface = &broken;
  expect(bad, "targetSurface");
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// The right hand (end of the right forearm) resting 1 cm off the left upper arm (radius 0.04):
// that arm carries the other hand and is left alone, though it is close to the chest.
TEST(TrunkClearance, ArmTheOtherHandRestsOnIsLeftAlone) {
  PosedSurface source = ChestSurface(0.04f);
  SurfaceCapsule& rightForearm = source.capsules[Index(LimbSegment::kRightLowerArm)];
  rightForearm.radius = 0.03f;
  // Midpoint of the left upper arm (0.1, 1.35, 0.15); the hand 0.04 + 0.03 + 0.01 above it, off
  // the axis direction (-0.2, -0.1, 0.3) (y is perpendicular enough to it for this distance).
  const glm::vec3 axis = glm::normalize(glm::vec3(-0.2f, -0.1f, 0.3f));
  const glm::vec3 side = glm::normalize(glm::cross(axis, glm::vec3(1, 0, 0)));
  rightForearm.endWorld = glm::vec3(0.1f, 1.35f, 0.15f) + 0.08f * side;
  rightForearm.startWorld = rightForearm.endWorld + glm::vec3(-0.25f, 0, 0.1f);
  TrunkClearances out;
  ASSERT_OK(RunClearance(source, ChestSurface(0.06f), 1.75f, 1.2f, &out));
  EXPECT_TRUE(out.arms[0].carriesOtherHand);
  EXPECT_FALSE(out.arms[0].active);
  EXPECT_NEAR(out.arms[0].sourceGap, 0.01f, 1e-6f);  // still measured
  // Moved 0.2 away, the hand no longer rests on it: the clearance is back.
  rightForearm.endWorld += 0.2f * side;
  rightForearm.startWorld += 0.2f * side;
  ASSERT_OK(RunClearance(source, ChestSurface(0.06f), 1.75f, 1.2f, &out));
  EXPECT_FALSE(out.arms[0].carriesOtherHand);
  EXPECT_TRUE(out.arms[0].active);
}

// With exemptArmsTheOtherForearmTouches off (the Retargeter's setting when contact anchoring
// keeps the resting hand on the arm), the same arm gets its full clearance: the hand is still
// reported, the weight is the midpoint's own (gap 0.01 is within half the activation gap: 1).
TEST(TrunkClearance, ArmTheOtherHandRestsOnIsClearedWithoutTheExemption) {
  PosedSurface source = ChestSurface(0.04f);
  SurfaceCapsule& rightForearm = source.capsules[Index(LimbSegment::kRightLowerArm)];
  rightForearm.radius = 0.03f;
  const glm::vec3 axis = glm::normalize(glm::vec3(-0.2f, -0.1f, 0.3f));
  const glm::vec3 side = glm::normalize(glm::cross(axis, glm::vec3(1, 0, 0)));
  rightForearm.endWorld = glm::vec3(0.1f, 1.35f, 0.15f) + 0.08f * side;
  rightForearm.startWorld = rightForearm.endWorld + glm::vec3(-0.25f, 0, 0.1f);
  const PosedSurface target = ChestSurface(0.06f);
  ComputeTrunkClearance stage;
  stage.sourceSurface = &source;
  stage.targetSurface = &target;
  stage.sourceHeight = 1.75f;
  stage.targetHeight = 1.2f;
  stage.exemptArmsTheOtherForearmTouches = false;
  TrunkClearances out;
  stage.output = &out;
  ASSERT_OK(stage.Run());
  EXPECT_TRUE(out.arms[0].carriesOtherHand);
  EXPECT_TRUE(out.arms[0].active);
  EXPECT_FLOAT_EQ(out.arms[0].weight, 1.0f);
  // The bound of the lone arm (ElbowBoundKeepsTheMidpointSphereOutside): 2 * 0.16 - n . shoulder.
  EXPECT_NEAR(out.arms[0].elbowBound, 0.32f, 1e-5f);
  // The IK's preference bound keeps the exemption (the other hand is 0.01 off this arm, within
  // half the activation gap): the bound no elbow can violate, n . shoulder - |upper arm|.
  EXPECT_NEAR(out.arms[0].preferenceBound, -std::sqrt(0.14f), 1e-5f);
}

// Folded arms (CMU 05_03 onto the child): the right forearm crosses 4 cm in front of the left
// forearm, its hand far from the left upper arm. Pushing the left elbow out of the chest would
// swap the crossed forearms' order, so that arm is left alone too; 20 cm further, it is not.
TEST(TrunkClearance, ArmTheOtherForearmCrossesIsLeftAlone) {
  PosedSurface source = ChestSurface(0.04f);
  SurfaceCapsule& rightForearm = source.capsules[Index(LimbSegment::kRightLowerArm)];
  // The left forearm (radius 0.04) is at z = 0.33 where y = 1.15: gap 0.45 - 0.33 - 0.08 = 0.04.
  rightForearm.startWorld = {-0.3f, 1.15f, 0.45f};
  rightForearm.endWorld = {0.2f, 1.15f, 0.45f};
  TrunkClearances out;
  ASSERT_OK(RunClearance(source, ChestSurface(0.06f), 1.75f, 1.2f, &out));
  EXPECT_TRUE(out.arms[0].carriesOtherHand);
  EXPECT_FALSE(out.arms[0].active);
  rightForearm.startWorld.z += 0.2f;
  rightForearm.endWorld.z += 0.2f;
  ASSERT_OK(RunClearance(source, ChestSurface(0.06f), 1.75f, 1.2f, &out));
  EXPECT_FALSE(out.arms[0].carriesOtherHand);
  EXPECT_TRUE(out.arms[0].active);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Slack of the elbow half-space at a fixed elbow point: what the IK sees.
// A slack above the upper arm's length can never bind: it is clipped there (and an inactive
// clearance is that), so the measure is continuous exactly where the IK's feasible set is.
float SlackAt(const TrunkClearance& c, const glm::vec3& elbow) {
  constexpr float kNeverBinding = 0.3f;
  return c.active ? std::min(kNeverBinding, glm::dot(c.normalWorld, elbow) - c.elbowBound)
                  : kNeverBinding;
}

// Moves the left upper arm so that its midpoint is at `mid` (same direction and length).
void PlaceLeftUpperArm(PosedSurface* s, const glm::vec3& mid) {
  SurfaceCapsule& c = s->capsules[Index(LimbSegment::kLeftUpperArm)];
  const glm::vec3 half = 0.5f * (c.endWorld - c.startWorld);
  c.startWorld = mid - half;
  c.endWorld = mid + half;
}

// A convex corner: the chest front (z = 0.1, x <= 0.2) and a side (x = 0.2, z <= 0.1). The arm
// goes around it; the nearest triangle changes at the edge, the blended plane must not jump. A
// hard switch between the two planes would jump by several centimetres at a fixed elbow.
TEST(TrunkClearance, ContinuousWhereTheNearestTriangleChanges) {
  PosedSurface s = ChestSurface(0.04f);
  s.triangles[5] = test::MakeSurfaceTriangle({-1, 0, 0.1f}, {0.2f, 0, 0.1f}, {0.2f, 2, 0.1f});
  s.triangles[6] = test::MakeSurfaceTriangle({0.2f, 0, 0.1f}, {0.2f, 0, -1}, {0.2f, 2, 0.1f});
  const glm::vec3 elbow(0.3f, 1.3f, 0.3f);
  float previous = 0.0f, largestStep = 0.0f;
  int changes = 0, lastTriangle = -1;
  const int steps = 400;
  for (int i = 0; i <= steps; ++i) {
    // 6 cm in front of the front face, sideways past the edge (x = 0.1 -> 0.26), then down
    // beside the side face (z = 0.16 -> 0): the nearest face changes where z crosses 0.1.
    const float t = 2.0f * static_cast<float>(i) / steps;
    const glm::vec3 mid = t < 1.0f ? glm::vec3(0.1f + 0.16f * t, 1.35f, 0.16f)
                                   : glm::vec3(0.26f, 1.35f, 0.16f - 0.16f * (t - 1.0f));
    PlaceLeftUpperArm(&s, mid);
    TrunkClearances out;
    ASSERT_OK(RunClearance(s, s, 1.75f, 1.75f, &out));
    ASSERT_TRUE(out.arms[0].active) << i;
    EXPECT_NEAR(out.arms[0].weight, 1.0f, 1e-6f);
    if (out.arms[0].triangle != lastTriangle) ++changes;
    lastTriangle = out.arms[0].triangle;
    const float slack = SlackAt(out.arms[0], elbow);
    if (i > 0) largestStep = std::max(largestStep, std::fabs(slack - previous));
    previous = slack;
  }
  EXPECT_EQ(changes, 2);  // front, then side: the nearest triangle did change
  // Steps of 0.8 mm along the path: the slack moves by about as much, never a jump.
  EXPECT_LT(largestStep, 3e-3f);
}

// The arm leaving the chest (gap 0 to 10 cm): the bound fades from full to none continuously.
TEST(TrunkClearance, ContinuousAsTheArmLeavesTheChest) {
  PosedSurface s = ChestSurface(0.04f);
  const glm::vec3 elbow(0.0f, 1.3f, 0.12f);
  float previous = 0.0f, largestStep = 0.0f;
  bool sawPartial = false;
  for (int i = 0; i <= 500; ++i) {
    const float gap = 0.1f * static_cast<float>(i) / 500.0f;
    PlaceLeftUpperArm(&s, {0.1f, 1.35f, 0.1f + 0.04f + gap});
    TrunkClearances out;
    ASSERT_OK(RunClearance(s, s, 1.75f, 1.75f, &out));
    EXPECT_NEAR(out.arms[0].sourceGap, gap, 1e-5f);
    sawPartial = sawPartial || (out.arms[0].weight > 0.1f && out.arms[0].weight < 0.9f);
    const float slack = SlackAt(out.arms[0], elbow);
    if (i > 0) largestStep = std::max(largestStep, std::fabs(slack - previous));
    previous = slack;
  }
  EXPECT_TRUE(sawPartial);
  EXPECT_LT(largestStep, 0.02f);  // 0.2 mm steps; the relaxed bound moves at most ~1 cm a step
}

}  // namespace
}  // namespace egomap
