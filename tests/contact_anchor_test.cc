// Contact anchoring of the end joints (contact_anchor.h, docs/choices.md "Contact anchoring"),
// against hand-computed shifts on a hand-built surface: one floor-like triangle z = 0 facing +Z
// (element 3) and the right upper arm capsule along x at y = 1, z = 0.5, radius 0.05 (element
// kTrunkTriangleCount + 2). Every other triangle is degenerate far away, every other capsule far.
#include "engine/contact_anchor.h"
#include "engine/denormalization.h"

#include <gtest/gtest.h>

#include <cmath>

#include "egocentric_test_pose.h"
#include "test_util.h"

namespace egomap {
namespace {

constexpr int kTriangle = 3;
constexpr int kCapsule = kTrunkTriangleCount + Index(LimbSegment::kRightUpperArm);
constexpr int kHand = 1;   // left hand (an end joint)
constexpr int kElbow = 0;  // left elbow (a mid joint)
constexpr float kHeight = 1.0f;

PosedSurface TestSurface() {
  PosedSurface s{};
  const glm::vec3 far(0, -10, 0);
  for (auto& t : s.triangles) t = test::MakeSurfaceTriangle(far, far, far);
  s.triangles[kTriangle] = test::MakeSurfaceTriangle({-1, -1, 0}, {1, -1, 0}, {0, 1, 0});
  for (auto& v : s.verticesWorld) v = far;
  for (auto& c : s.capsules) {
    c.startWorld = {5, 5, 5};
    c.endWorld = {5, 6, 5};
    c.radius = 0.04f;
    c.frameWorld = glm::quat(1, 0, 0, 0);
    c.length = 1.0f;
  }
  SurfaceCapsule& arm = s.capsules[Index(LimbSegment::kRightUpperArm)];
  arm.startWorld = {-0.5f, 1, 0.5f};
  arm.endWorld = {0.5f, 1, 0.5f};
  arm.radius = 0.05f;
  arm.length = 1.0f;
  return s;
}

// Joint j uses `elements` with their source |v| and candidates; its blended target is `blended`.
struct Fixture {
  PosedSurface surface = TestSurface();
  EgocentricCoordinates coordinates{};
  EgocentricTargets targets{};
  ContactAnchors report{};

  void Use(int joint, int element, float sourceDistance, const glm::vec3& candidate) {
    coordinates.debug[joint][element].displacementWorld = glm::vec3(0, 0, sourceDistance);
    targets.normalizedImportance[joint][element] = 0.5f;
    targets.candidatePositionWorld[joint][element] = candidate;
  }
  AnchorContacts Stage() {
    AnchorContacts stage;
    stage.coordinates = &coordinates;
    stage.targetSurface = &surface;
    stage.targets = &targets;
    stage.sourceHeight = kHeight;
    stage.output = &report;
    return stage;
  }
};

// Source gap 0.01 <= 0.015: full weight. The blend put the hand 0.08 above the triangle's plane,
// the triangle's own candidate says 0.03: the hand goes down 0.05 along +Z, keeping x and y.
TEST(ContactAnchor, TriangleTakesItsCandidatesPlaneDistance) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.01f, {0.3f, 0.2f, 0.03f});
  f.targets.positionWorld[kHand] = {0.1f, -0.2f, 0.08f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_NEAR(f.targets.positionWorld[kHand].x, 0.1f, 1e-6f);
  EXPECT_NEAR(f.targets.positionWorld[kHand].y, -0.2f, 1e-6f);
  EXPECT_NEAR(f.targets.positionWorld[kHand].z, 0.03f, 1e-6f);
  EXPECT_FLOAT_EQ(f.report.joints[kHand].weight, 1.0f);
  EXPECT_EQ(f.report.joints[kHand].element, kTriangle);
  EXPECT_NEAR(f.report.joints[kHand].shiftWorld.z, -0.05f, 1e-6f);
}

// A blended target behind the plane (inside the body) comes back out to the candidate's side.
TEST(ContactAnchor, TargetBehindTheTriangleComesOut) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.0f, {0, 0, 0.02f});
  f.targets.positionWorld[kHand] = {0, 0, -0.03f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_NEAR(f.targets.positionWorld[kHand].z, 0.02f, 1e-6f);
}

// Capsule: the radial distance from the axis. The blend is 0.15 from the axis straight above it
// (y = 1.15), the capsule's candidate 0.09 from the axis (elsewhere along it): y = 1.09, x kept.
TEST(ContactAnchor, CapsuleTakesItsCandidatesRadialDistance) {
  Fixture f;
  f.Use(kHand, kCapsule, 0.012f, {-0.2f, 1.0f, 0.59f});
  f.targets.positionWorld[kHand] = {0.25f, 1.15f, 0.5f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_NEAR(f.targets.positionWorld[kHand].x, 0.25f, 1e-6f);
  EXPECT_NEAR(f.targets.positionWorld[kHand].y, 1.09f, 1e-6f);
  EXPECT_NEAR(f.targets.positionWorld[kHand].z, 0.5f, 1e-6f);
}

// The limb radius at the source joint makes the gap: |v| 0.045 - r_J 0.03 = 0.015 (full); with
// |v| = 0.0575 the gap is 0.0275, halfway from 0.015 to 0.04: smoothstep(0.5) = 0.5.
TEST(ContactAnchor, WeightFadesWithTheSourceGap) {
  const std::array<float, kEgocentricJointCount> radius{0.05f, 0.03f, 0.05f, 0.03f,
                                                        0.06f, 0.04f, 0.06f, 0.04f};
  for (const auto& [distance, weight] :
       {std::pair{0.045f, 1.0f}, std::pair{0.0575f, 0.5f}, std::pair{0.07f, 0.0f}}) {
    Fixture f;
    f.Use(kHand, kTriangle, distance, {0, 0, 0.02f});
    f.targets.positionWorld[kHand] = {0, 0, 0.1f};
    AnchorContacts stage = f.Stage();
    stage.sourceJointRadius = &radius;
    ASSERT_OK(stage.Run());
    EXPECT_NEAR(f.report.joints[kHand].weight, weight, 1e-6f) << distance;
    EXPECT_NEAR(f.targets.positionWorld[kHand].z, 0.1f - weight * 0.08f, 1e-6f) << distance;
  }
}

// Far from every element (gap >= 4 % of the height): the target is the blend's.
TEST(ContactAnchor, NoContactLeavesTheBlend) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.2f, {0, 0, 0.02f});
  f.targets.positionWorld[kHand] = {0, 0, 0.3f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_EQ(f.targets.positionWorld[kHand], glm::vec3(0, 0, 0.3f));
  EXPECT_FLOAT_EQ(f.report.joints[kHand].weight, 0.0f);
}

// Two elements equally near: each shift counts half (soft minimum of equal gaps). The triangle
// says z 0.08 -> 0.03 (-0.05 along z); the capsule is far in z but its shift is radial: blend at
// (0, 0.5, 0.08) is sqrt(0.25 + 0.1764) = 0.6529 from the axis point (0, 1, 0.5), its candidate
// 0.6 away: -0.0529 along the unit radial (0, -0.5, -0.42) / 0.6529.
TEST(ContactAnchor, EquallyNearElementsShareTheShift) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.01f, {0, 0, 0.03f});
  f.Use(kHand, kCapsule, 0.01f, {0, 1.6f, 0.5f});
  f.targets.positionWorld[kHand] = {0, 0.5f, 0.08f};
  ASSERT_OK(f.Stage().Run());
  const glm::vec3 radial = glm::vec3(0, -0.5f, -0.42f);
  const float have = glm::length(radial);
  const glm::vec3 capsuleShift = (0.6f - have) / have * radial;
  const glm::vec3 expected =
      glm::vec3(0, 0.5f, 0.08f) + 0.5f * (glm::vec3(0, 0, -0.05f) + capsuleShift);
  EXPECT_NEAR(glm::length(f.targets.positionWorld[kHand] - expected), 0.0f, 1e-6f);
}

// The shift is continuous where the nearest element changes: sweep the triangle's source gap
// past the capsule's and check that consecutive targets differ by little.
TEST(ContactAnchor, ContinuousWhereTheNearestElementChanges) {
  glm::vec3 previous(0.0f);
  float largestStep = 0.0f;
  for (int i = 0; i <= 200; ++i) {
    Fixture f;
    f.Use(kHand, kTriangle, 0.005f + 0.0001f * i, {0, 0, 0.03f});
    f.Use(kHand, kCapsule, 0.015f, {0, 1.6f, 0.5f});
    f.targets.positionWorld[kHand] = {0, 0.5f, 0.08f};
    ASSERT_OK(f.Stage().Run());
    if (i > 0)
      largestStep = std::max(largestStep, glm::length(f.targets.positionWorld[kHand] - previous));
    previous = f.targets.positionWorld[kHand];
  }
  // The whole sweep moves the target by at most 0.05 + 0.05; 200 steps of 1e-4 in the gap.
  EXPECT_LT(largestStep, 2e-3f);
  EXPECT_GT(largestStep, 0.0f);
}

// With the effector extent the source gap of an entry is |v| minus the hand's extent toward the
// element, capped at the limb radius r_J = 0.03: the fingers' 0.15 m toward the triangle (|v|
// 0.05) would make its gap -0.10 and win the soft minimum; capped, its gap is 0.02 and the capsule
// the palm rests on (|v| 0.035, palm extent 0.025: gap 0.01) is the anchored element. Soft-minimum
// weights exp(-(g - 0.01) / 0.005) - exp(-6): triangle exp(-2) - exp(-6), capsule 1 - exp(-6).
TEST(ContactAnchor, EffectorExtentCappedAtTheLimbRadius) {
  const std::array<float, kEgocentricJointCount> radius{0.05f, 0.03f, 0.05f, 0.03f,
                                                        0.06f, 0.04f, 0.06f, 0.04f};
  Fixture f;
  f.Use(kHand, kTriangle, 0.05f, {0, 0.5f, 0.03f});
  f.coordinates.debug[kHand][kTriangle].limbExtent = 0.15f;
  f.Use(kHand, kCapsule, 0.035f, {0, 1.6f, 0.5f});
  f.coordinates.debug[kHand][kCapsule].limbExtent = 0.025f;
  f.targets.positionWorld[kHand] = {0, 0.5f, 0.08f};
  AnchorContacts stage = f.Stage();
  stage.sourceJointRadius = &radius;
  stage.entryLimbExtent = true;
  ASSERT_OK(stage.Run());
  EXPECT_EQ(f.report.joints[kHand].element, kCapsule);
  EXPECT_FLOAT_EQ(f.report.joints[kHand].weight, 1.0f);
  const float floorWeight = std::exp(-6.0f);
  const float wTriangle = std::exp(-2.0f) - floorWeight, wCapsule = 1.0f - floorWeight;
  const glm::vec3 radial = glm::vec3(0, -0.5f, -0.42f);  // blend - axis point (0, 1, 0.5)
  const float have = glm::length(radial);
  const glm::vec3 capsuleShift = (0.6f - have) / have * radial;
  const glm::vec3 triangleShift(0, 0, -0.05f);
  const glm::vec3 expected = glm::vec3(0, 0.5f, 0.08f) + (wTriangle * triangleShift +
                                                          wCapsule * capsuleShift) /
                                                             (wTriangle + wCapsule);
  EXPECT_NEAR(glm::length(f.targets.positionWorld[kHand] - expected), 0.0f, 1e-6f);
}

// Elbows and knees are left alone unless asked (contact_anchor.h).
TEST(ContactAnchor, MidJointsOnlyWhenAsked) {
  Fixture f;
  f.Use(kElbow, kTriangle, 0.01f, {0, 0, 0.03f});
  f.targets.positionWorld[kElbow] = {0, 0, 0.08f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_NEAR(f.targets.positionWorld[kElbow].z, 0.08f, 1e-7f);
  AnchorContacts stage = f.Stage();
  stage.midJoints = true;
  ASSERT_OK(stage.Run());
  EXPECT_NEAR(f.targets.positionWorld[kElbow].z, 0.03f, 1e-6f);
}

// Unused entries (lambda-hat 0: own limb, degenerate on the target) never anchor.
TEST(ContactAnchor, UnusedEntriesAreIgnored) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.01f, {0, 0, 0.03f});
  f.targets.normalizedImportance[kHand][kTriangle] = 0.0f;
  f.targets.positionWorld[kHand] = {0, 0, 0.08f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_EQ(f.targets.positionWorld[kHand], glm::vec3(0, 0, 0.08f));
  EXPECT_EQ(f.report.joints[kHand].element, -1);
}

// The blend already where the candidate is (source = target): nothing moves.
TEST(ContactAnchor, BlendAtTheCandidateDoesNotMove) {
  Fixture f;
  f.Use(kHand, kCapsule, 0.0f, {0.1f, 1.0f, 0.58f});
  f.targets.positionWorld[kHand] = {0.3f, 1.0f, 0.58f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_NEAR(glm::length(f.targets.positionWorld[kHand] - glm::vec3(0.3f, 1.0f, 0.58f)), 0.0f,
              1e-7f);
}

// A blended target on the capsule's axis has no radial direction: no shift from that capsule.
TEST(ContactAnchor, TargetOnCapsuleAxis) {
  Fixture f;
  f.Use(kHand, kCapsule, 0.0f, {0.1f, 1.0f, 0.58f});
  f.targets.positionWorld[kHand] = {0.2f, 1.0f, 0.5f};
  ASSERT_OK(f.Stage().Run());
  EXPECT_EQ(f.targets.positionWorld[kHand], glm::vec3(0.2f, 1.0f, 0.5f));
  EXPECT_FLOAT_EQ(f.report.joints[kHand].weight, 1.0f);
}

TEST(ContactAnchorValidate, EachBadField) {
  Fixture f;
  auto expect = [](const AnchorContacts& stage, const char* fragment) {
    const Status s = stage.Validate();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
  };
  const AnchorContacts ok = f.Stage();
  EXPECT_OK(ok.Validate());
  AnchorContacts bad = ok;
  bad.coordinates = nullptr;
  expect(bad, "coordinates is null");
  bad = ok;
  bad.targetSurface = nullptr;
  expect(bad, "targetSurface is null");
  bad = ok;
  bad.targets = nullptr;
  expect(bad, "targets is null");
  bad = ok;
  bad.sourceHeight = 0.0f;
  expect(bad, "sourceHeight must be positive");
  bad = ok;
  bad.fullAnchorGap = -0.01f;
  expect(bad, "fullAnchorGap must be finite");
  bad = ok;
  bad.noAnchorGap = 0.01f;
  expect(bad, "noAnchorGap must be finite and greater");
  bad = ok;
  bad.blendWidth = 0.0f;
  expect(bad, "blendWidth must be positive");
  const std::array<float, kEgocentricJointCount> radius{0, 0, 0, -1, 0, 0, 0, 0};
  bad = ok;
  bad.sourceJointRadius = &radius;
  expect(bad, "sourceJointRadius[3]");
  f.targets.positionWorld[5].x = NAN;
  expect(ok, "targets->positionWorld[5] is not finite");
  f.targets.positionWorld[5].x = 0.0f;
  f.surface.capsules[0].radius = -1.0f;
  expect(ok, "targetSurface.capsules[leftUpperArm].radius");
}

TEST(ContactAnchorValidate, NonFiniteSourceHeight) {
  Fixture f;
  f.Use(kHand, kTriangle, 0.01f, {0, 0, 0.03f});
  f.targets.positionWorld[kHand] = {0, 0, 0.08f};
  AnchorContacts stage = f.Stage();
  EXPECT_TRUE(stage.Validate().ok());
  stage.sourceHeight = NAN;
  const Status status = stage.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("sourceHeight must be positive and finite"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace egomap
