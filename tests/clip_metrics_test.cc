// Clip metrics (core/src/eval/clip_metrics.cc) against hand-computed values.
#include "egomap/clip_metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace egomap {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr int kRequiredBones = 17;  // 22 canonical bones minus upperChest, 2 shoulders, 2 toes

Character MakeCharacter() {
  Expected<Character> c = BuildCharacter(test::MakeSyntheticHumanoid());
  EXPECT_TRUE(c.ok()) << c.message();
  return c.ok() ? *c : Character();
}

TEST(ClipMetrics, RotationAngleBetween) {
  const glm::quat x90 = glm::angleAxis(kPi / 2, glm::vec3(1, 0, 0));
  EXPECT_NEAR(RotationAngleBetween(glm::quat(1, 0, 0, 0), x90), kPi / 2, 1e-5f);
  EXPECT_NEAR(RotationAngleBetween(x90, -x90), 0.0f, 1e-3f);  // same rotation
  const glm::quat z30 = glm::angleAxis(kPi / 6, glm::vec3(0, 0, 1));
  EXPECT_NEAR(RotationAngleBetween(z30 * x90, x90), kPi / 6, 1e-5f);
  EXPECT_NEAR(RotationAngleBetween(glm::quat(1, 0, 0, 0), glm::angleAxis(kPi, glm::vec3(0, 1, 0))),
              kPi, 1e-3f);
}

TEST(ClipMetrics, CompareJointRotationsCountsRequiredBonesOnly) {
  const Character c = MakeCharacter();
  ASSERT_GT(c.height, 0.0f);
  std::vector<Transform> a = c.restLocal, b = c.restLocal;
  const int elbow = c.humanoid[HumanBone::kLeftLowerArm];
  ASSERT_GE(elbow, 0);
  b[elbow].rotation = glm::angleAxis(kPi / 3, glm::vec3(0, 0, 1)) * b[elbow].rotation;
  RotationDifference d = CompareJointRotations(c, a, b);
  EXPECT_NEAR(d.maxAngle, kPi / 3, 1e-4f);
  EXPECT_NEAR(d.meanAngle, kPi / 3 / kRequiredBones, 1e-5f);
  // An optional bone (toes) does not count.
  const int toes = c.humanoid[HumanBone::kLeftToes];
  if (toes >= 0) {
    std::vector<Transform> e = a;
    e[toes].rotation = glm::angleAxis(1.0f, glm::vec3(1, 0, 0)) * e[toes].rotation;
    EXPECT_NEAR(CompareJointRotations(c, a, e).maxAngle, 0.0f, 1e-6f);
  }
  // Wrong sizes: nothing measured.
  std::vector<Transform> shorter(a.begin(), a.end() - 1);
  EXPECT_EQ(CompareJointRotations(c, a, shorter).maxAngle, 0.0f);
}

TEST(ClipMetrics, LargestJointJumpIgnoresOptionalBones) {
  HumanoidPose p{}, q{};
  q.positionWorld[Index(HumanBone::kRightHand)] = glm::vec3(0.3f, 0.4f, 0.0f);  // 0.5
  q.positionWorld[Index(HumanBone::kHead)] = glm::vec3(0.0f, 0.2f, 0.0f);
  q.positionWorld[Index(HumanBone::kLeftToes)] = glm::vec3(2.0f, 0.0f, 0.0f);  // optional
  EXPECT_NEAR(LargestJointJump(p, q), 0.5f, 1e-6f);
  EXPECT_NEAR(LargestJointJump(q, q), 0.0f, 1e-6f);
}

TEST(ClipMetrics, FootHeightAboveRest) {
  const Character c = MakeCharacter();
  HumanoidPose pose = c.restPose;
  EXPECT_NEAR(FootHeightAboveRest(c, pose, 0), 0.0f, 1e-6f);
  pose.positionWorld[Index(HumanBone::kLeftFoot)] += glm::vec3(0.5f, 0.1f, 0.0f);
  EXPECT_NEAR(FootHeightAboveRest(c, pose, 0), 0.1f, 1e-5f);
  EXPECT_NEAR(FootHeightAboveRest(c, pose, 1), 0.0f, 1e-6f);
}

// Three frames with every value chosen by hand (lengths in heights H of the one character used as
// source and target):
//   frame 0: two joints in contact (errors 0.01, 0.03), trunk penetration 0.1 H, target left foot
//            0.01 H up; both source feet planted.
//   frame 1: no contact; the target left foot moves 0.03 H sideways, 0.04 H forward (slide and
//            jump 0.05 H); the baseline differs from the method by 30 degrees at one joint.
//   frame 2: no contact; the source left foot lifts 0.1 H (no longer planted); the target is back
//            at rest (jump sqrt(0.03^2 + 0.01^2 + 0.04^2) H); the baseline equals the method.
TEST(ClipMetrics, AccumulatorSummarisesHandBuiltFrames) {
  const Character c = MakeCharacter();
  const float h = c.height;
  ASSERT_GT(h, 0.0f);
  const int leftFoot = Index(HumanBone::kLeftFoot);
  std::vector<Transform> local = c.restLocal, turned = c.restLocal;
  const int knee = c.humanoid[HumanBone::kRightLowerLeg];
  turned[knee].rotation = glm::angleAxis(kPi / 6, glm::vec3(1, 0, 0)) * turned[knee].rotation;

  ClipMetricsOptions options;
  options.frameRate = 30.0f;
  ClipMetricsAccumulator acc(c, c, options);
  ClipFrameMetrics frame;

  HumanoidPose source = c.restPose, target = c.restPose;
  target.positionWorld[leftFoot].y += 0.01f * h;
  FrameContactMetrics contacts;
  contacts.inContact[0] = contacts.inContact[1] = true;
  contacts.contactError[0] = 0.01f;
  contacts.contactError[1] = 0.03f;
  contacts.maxContactError = 0.03f;
  contacts.contactCount = 2;
  contacts.trunkPenetration = 0.1f * h;
  contacts.orderViolations = 3;
  acc.AddFrame(source, target, local, turned, contacts, &frame);
  EXPECT_NEAR(frame.meanContactError, 0.02f, 1e-6f);
  EXPECT_NEAR(frame.maxContactError, 0.03f, 1e-6f);
  EXPECT_EQ(frame.fidelityMeanDegrees, -1.0f);  // contact frame: no fidelity
  EXPECT_NEAR(frame.footHeight[0], 0.01f, 1e-5f);
  EXPECT_NEAR(frame.footHeight[1], 0.0f, 1e-5f);
  EXPECT_EQ(frame.footSlide[0], -1.0f);  // no previous frame
  EXPECT_EQ(frame.jump, 0.0f);

  target.positionWorld[leftFoot] += glm::vec3(0.03f * h, 0.0f, 0.04f * h);
  acc.AddFrame(source, target, local, turned, FrameContactMetrics(), &frame);
  EXPECT_EQ(frame.meanContactError, -1.0f);
  EXPECT_NEAR(frame.fidelityMaxDegrees, 30.0f, 1e-3f);
  EXPECT_NEAR(frame.fidelityMeanDegrees, 30.0f / kRequiredBones, 1e-3f);
  EXPECT_NEAR(frame.footSlide[0], 0.05f, 1e-5f);
  EXPECT_NEAR(frame.footSlide[1], 0.0f, 1e-6f);
  EXPECT_NEAR(frame.jump, 0.05f, 1e-5f);

  source.positionWorld[leftFoot].y += 0.1f * h;
  target = c.restPose;
  acc.AddFrame(source, target, local, local, FrameContactMetrics(), &frame);
  EXPECT_EQ(frame.footHeight[0], -1.0f);  // source foot lifted: not planted
  EXPECT_NEAR(frame.footHeight[1], 0.0f, 1e-5f);
  EXPECT_NEAR(frame.fidelityMaxDegrees, 0.0f, 1e-3f);
  const float backJump = std::sqrt(0.03f * 0.03f + 0.01f * 0.01f + 0.04f * 0.04f);
  EXPECT_NEAR(frame.jump, backJump, 1e-5f);

  const ClipMetrics m = acc.Summary();
  EXPECT_EQ(m.frameCount, 3);
  EXPECT_EQ(m.contactFrames, 1);
  EXPECT_EQ(m.contactSamples, 2);
  EXPECT_NEAR(m.meanContactError, 0.02f, 1e-6f);
  EXPECT_NEAR(m.maxContactError, 0.03f, 1e-6f);
  EXPECT_NEAR(m.meanTrunkPenetration, 0.1f / 3, 1e-6f);
  EXPECT_NEAR(m.maxTrunkPenetration, 0.1f, 1e-6f);
  EXPECT_NEAR(m.meanOrderViolations, 1.0f, 1e-6f);
  EXPECT_EQ(m.noContactFrames, 2);
  EXPECT_NEAR(m.fidelityMeanDegrees, 30.0f / kRequiredBones / 2, 1e-3f);
  EXPECT_NEAR(m.fidelityMaxDegrees, 30.0f, 1e-3f);
  EXPECT_NEAR(m.maxJump, backJump, 1e-5f);
  EXPECT_NEAR(m.sourceMaxJump, 0.1f, 1e-5f);
  EXPECT_EQ(m.plantedSamples, 5);  // 2 + 2 + 1
  EXPECT_NEAR(m.meanFootHeight, 0.02f / 5, 1e-5f);
  EXPECT_NEAR(m.maxFootHeight, 0.01f, 1e-5f);
  EXPECT_NEAR(m.meanFootSlide, 0.05f / 3, 1e-5f);  // (0.05 + 0 + 0) over 3 planted pairs
  EXPECT_NEAR(m.sourceMeanFootSlide, 0.0f, 1e-6f);
}

TEST(ClipMetrics, FastSourceFootIsNotPlanted) {
  const Character c = MakeCharacter();
  ClipMetricsOptions options;
  options.frameRate = 30.0f;
  ClipMetricsAccumulator acc(c, c, options);
  HumanoidPose source = c.restPose;
  acc.AddFrame(source, source, c.restLocal, {}, FrameContactMetrics(), nullptr);
  // 0.01 H per frame at 30 fps = 0.3 H/s, above the 0.15 H/s planted speed.
  source.positionWorld[Index(HumanBone::kRightFoot)].x += 0.01f * c.height;
  ClipFrameMetrics frame;
  acc.AddFrame(source, source, c.restLocal, {}, FrameContactMetrics(), &frame);
  EXPECT_EQ(frame.footHeight[1], -1.0f);
  EXPECT_GE(frame.footHeight[0], 0.0f);
  EXPECT_EQ(acc.Summary().noContactFrames, 0);  // no baseline given: no fidelity
  EXPECT_EQ(acc.Summary().plantedSamples, 3);
}

}  // namespace
}  // namespace egomap
