// Contact metrics (METHOD.md section 8, docs/choices.md "Contact error") against hand-computed
// numbers on the small test body of egocentric_test_pose.h.
#include "egomap/metrics.h"
#include "eval/contact_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "egocentric_test_pose.h"

namespace egomap {
namespace {

constexpr int kLeftHand = 1;

// The reaching pose puts the left hand 0.1 in front of the belly triangle (z = 0.12 plane, hand at
// z = 0.22); its forearm capsule has radius 0.04, so the hand's gap is 0.06.
TEST(ContactMetrics, GapIsTheDistanceMinusTheLimbRadius) {
  const HumanoidPose pose = test::MakeReachingPose();
  const PosedSurface surface = test::MakeTestSurface(pose);
  FrameContactMetrics m;
  MeasureFrameContacts(pose, surface, 1.75f, pose, surface, 1.75f, nullptr, {}, &m);
  ASSERT_EQ(m.element[kLeftHand], test::TestTriangleElement(test::kBelly));
  EXPECT_NEAR(m.sourceDistance[kLeftHand], 0.1f, 1e-5f);
  EXPECT_NEAR(m.sourceGap[kLeftHand], 0.06f, 1e-5f);
  EXPECT_NEAR(m.targetGap[kLeftHand], 0.06f, 1e-5f);
  EXPECT_TRUE(m.inContact[kLeftHand]);  // 0.1 < 0.09 * 1.75
  EXPECT_FLOAT_EQ(m.contactError[kLeftHand], 0.0f);
  EXPECT_FLOAT_EQ(m.centreContactError[kLeftHand], 0.0f);
}

// Target: 1.2 m tall, hand 1 cm further out, forearm radius 0.05 (thicker): gap 0.1 + 0.01 - 0.05.
// Error |0.06 / 1.2 - 0.06 / 1.75|; the centre version |0.11 / 1.2 - 0.1 / 1.75|.
TEST(ContactMetrics, ErrorComparesHeightNormalisedGaps) {
  const HumanoidPose source = test::MakeReachingPose();
  const PosedSurface sourceSurface = test::MakeTestSurface(source);
  HumanoidPose target = source;
  const glm::vec3 hand = test::PositionOf(target, HumanBone::kLeftHand);
  test::SetPosition(&target, HumanBone::kLeftHand, hand + glm::vec3(0, 0, 0.01f));
  PosedSurface targetSurface = test::MakeTestSurface(target);
  targetSurface.capsules[Index(LowerSegment(Limb::kLeftArm))].radius = 0.05f;
  FrameContactMetrics m;
  MeasureFrameContacts(source, sourceSurface, 1.75f, target, targetSurface, 1.2f, nullptr, {}, &m);
  EXPECT_NEAR(m.targetGap[kLeftHand], 0.06f, 1e-5f);
  EXPECT_NEAR(m.contactError[kLeftHand], std::fabs(0.06f / 1.2f - 0.06f / 1.75f), 1e-5f);
  EXPECT_NEAR(m.centreContactError[kLeftHand], std::fabs(0.11f / 1.2f - 0.1f / 1.75f), 1e-5f);
}

// A uniformly scaled target (pose, surface and radii) has no contact error at all.
TEST(ContactMetrics, UniformlyScaledTargetHasNoError) {
  const HumanoidPose source = test::MakeReachingPose();
  const float scale = 0.6f;
  const HumanoidPose target = test::TransformPose(source, glm::quat(1, 0, 0, 0), scale, {});
  FrameContactMetrics m;
  MeasureFrameContacts(source, test::MakeTestSurface(source), 1.75f, target,
                       test::MakeTestSurface(target, scale), scale * 1.75f, nullptr, {}, &m);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_NEAR(m.targetGap[j], scale * m.sourceGap[j], 1e-5f) << j;
    EXPECT_NEAR(m.contactError[j], 0.0f, 1e-5f) << j;
  }
}

// With effectorExtent the hand's gap is its own extent's: a hand whose skin reaches 3 cm toward
// the belly (one support point 0.03 along the world -z, in the hand's canonical frame) is 0.1 -
// 0.03 off it; the source's hand reaches 2 cm (gap 0.08). Without the option, or without a shape
// on one side, the forearm sphere (0.06) as before; the elbows are measured as before either way.
TEST(ContactMetrics, EffectorExtentMeasuresTheHandByItsOwnSkin) {
  const HumanoidPose pose = test::MakeReachingPose();
  const PosedSurface surface = test::MakeTestSurface(pose);
  const glm::quat toCanonical = glm::inverse(pose.rotationWorld[Index(HumanBone::kLeftHand)]);
  std::array<EffectorShape, kEffectorCount> source{}, target{};
  source[Index(Limb::kLeftArm)].pointCanonical.fill(toCanonical * glm::vec3(0, 0, -0.02f));
  target[Index(Limb::kLeftArm)].pointCanonical.fill(toCanonical * glm::vec3(0, 0, -0.03f));
  source[Index(Limb::kLeftArm)].calibrated = target[Index(Limb::kLeftArm)].calibrated = true;
  ContactMetricsOptions options;
  options.effectorExtent = true;
  FrameContactMetrics m, plain;
  MeasureFrameContacts(pose, surface, 1.75f, pose, surface, 1.75f, nullptr, {}, &plain);
  MeasureFrameContacts(pose, surface, 1.75f, pose, surface, 1.75f, nullptr, options, &m, &source,
                       &target);
  EXPECT_NEAR(m.sourceGap[kLeftHand], 0.08f, 1e-5f);
  EXPECT_NEAR(m.targetGap[kLeftHand], 0.07f, 1e-5f);
  EXPECT_NEAR(m.contactError[kLeftHand], 0.01f / 1.75f, 1e-5f);
  EXPECT_FLOAT_EQ(m.sourceGap[0], plain.sourceGap[0]);  // the left elbow
  MeasureFrameContacts(pose, surface, 1.75f, pose, surface, 1.75f, nullptr, {}, &m, &source,
                       &target);
  EXPECT_NEAR(m.targetGap[kLeftHand], 0.06f, 1e-5f);
  target[Index(Limb::kLeftArm)].calibrated = false;
  MeasureFrameContacts(pose, surface, 1.75f, pose, surface, 1.75f, nullptr, options, &m, &source,
                       &target);
  EXPECT_NEAR(m.targetGap[kLeftHand], 0.06f, 1e-5f);
}

}  // namespace
}  // namespace egomap
