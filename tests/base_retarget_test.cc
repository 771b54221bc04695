// Base retarget (METHOD.md section 6) and Character construction on synthetic humanoids.
#include "engine/base_retarget.h"

#include <gtest/gtest.h>

#include <glm/gtc/constants.hpp>

#include "egomap/character.h"
#include "test_util.h"

namespace egomap {
namespace {

using test::MakeSyntheticHumanoid;
using test::SyntheticHumanoidOptions;

Character Build(const SyntheticHumanoidOptions& o, const std::string& name = "c") {
  CharacterOptions options;
  options.name = name;
  auto c = BuildCharacter(MakeSyntheticHumanoid(o), options);
  EXPECT_TRUE(c.ok()) << c.message();
  return *c;
}

// A pose with every arm and leg joint and the spine turned: elbows bent, a leg lifted.
std::vector<Transform> SomePose(const Character& c) {
  std::vector<Transform> local = c.restLocal;
  auto turn = [&](HumanBone b, float degrees, glm::vec3 axis) {
    int j = c.humanoid[b];
    local[j].rotation = glm::normalize(local[j].rotation * glm::angleAxis(glm::radians(degrees), glm::normalize(axis)));
  };
  turn(HumanBone::kSpine, 10, {1, 0, 0});
  turn(HumanBone::kLeftUpperArm, 40, {0, 1, 1});
  turn(HumanBone::kLeftLowerArm, 70, {0, 0, 1});
  turn(HumanBone::kRightUpperArm, -30, {1, 1, 0});
  turn(HumanBone::kRightLowerArm, 50, {0, 1, 0});
  turn(HumanBone::kLeftUpperLeg, 35, {1, 0, 0});
  turn(HumanBone::kLeftLowerLeg, -60, {1, 0, 0});
  turn(HumanBone::kHead, 20, {0, 1, 0});
  local[c.humanoid[HumanBone::kHips]].translation += glm::vec3(0.1f, -0.05f, 0.2f);
  return local;
}

struct Result {
  std::vector<Transform> local;
  std::vector<glm::mat4> global;
};

Result Retarget(const Character& source, const Character& target, const std::vector<Transform>& sourceLocal) {
  auto map = BuildBaseRetargetMap(source, target);
  EXPECT_TRUE(map.ok()) << map.message();
  std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
  EXPECT_TRUE(ComputeGlobalMatrices(source.skeleton, sourceLocal, sourceGlobal).ok());
  Result r;
  r.local.resize(target.skeleton.jointCount());
  r.global.resize(target.skeleton.jointCount());
  BaseRetarget stage;
  stage.source = &source;
  stage.target = &target;
  stage.map = &*map;
  stage.sourceGlobalWorld = sourceGlobal;
  stage.targetLocalOut = Span<Transform>(r.local);
  stage.targetGlobalWorldOut = Span<glm::mat4>(r.global);
  Status st = stage.Run();
  EXPECT_TRUE(st.ok()) << st.message();
  return r;
}

glm::vec3 Pos(const Character& c, const std::vector<glm::mat4>& g, HumanBone b) {
  return PositionOf(g[c.resolvedJoint[Index(b)]]);
}

TEST(Character, CanonicalFrameAtRestFollowsBonesAndForward) {
  Character c = Build({});
  EXPECT_NEAR(c.forwardWorld.z, 1.0f, 1e-5f);
  // Left upper arm in a T-pose points to +X (the character's left), its +Z is forward.
  glm::quat q = c.restPose.rotationWorld[Index(HumanBone::kLeftUpperArm)];
  EXPECT_NEAR((q * glm::vec3(0, 1, 0)).x, 1.0f, 1e-5f);
  EXPECT_NEAR((q * glm::vec3(0, 0, 1)).z, 1.0f, 1e-5f);
  // Legs point down.
  glm::quat leg = c.restPose.rotationWorld[Index(HumanBone::kRightUpperLeg)];
  EXPECT_NEAR((leg * glm::vec3(0, 1, 0)).y, -1.0f, 1e-5f);
}

TEST(Character, HeightFromHeadJointForSkeletonOnly) {
  Character c = Build({});
  const float headY = c.restPose.positionWorld[Index(HumanBone::kHead)].y;
  EXPECT_NEAR(c.floorY, 0.0f, 1e-6f);
  EXPECT_NEAR(c.height, headY / 0.93f, 1e-5f);
  EXPECT_NEAR(c.hipsHeight, 0.94f, 1e-5f);
}

TEST(Character, OptionalBonesResolveToRequiredParent) {
  Character c = Build({});
  EXPECT_EQ(c.humanoid[HumanBone::kUpperChest], -1);
  EXPECT_EQ(c.resolvedJoint[Index(HumanBone::kUpperChest)], c.humanoid[HumanBone::kChest]);
}

TEST(BaseRetarget, SourceEqualsTargetGivesTheMotionBack) {
  Character c = Build({});
  std::vector<Transform> pose = SomePose(c);
  Result r = Retarget(c, c, pose);
  std::vector<glm::mat4> expected(c.skeleton.jointCount());
  ASSERT_OK(ComputeGlobalMatrices(c.skeleton, pose, expected));
  for (int j = 0; j < c.skeleton.jointCount(); ++j) {
    EXPECT_LT(AngleOf(glm::inverse(RotationOf(expected[j])) * RotationOf(r.global[j])), 1e-4f)
        << c.skeleton.names[j];
    EXPECT_LT(glm::length(PositionOf(expected[j]) - PositionOf(r.global[j])), 1e-5f) << c.skeleton.names[j];
  }
}

TEST(BaseRetarget, UniformlyScaledTargetGivesTheMotionScaled) {
  Character source = Build({});
  SyntheticHumanoidOptions big;
  big.scale = 1.5f;
  Character target = Build(big);
  std::vector<Transform> pose = SomePose(source);
  Result r = Retarget(source, target, pose);
  std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
  ASSERT_OK(ComputeGlobalMatrices(source.skeleton, pose, sourceGlobal));
  for (int b = 0; b < kHumanBoneCount; ++b) {
    glm::vec3 expected = Pos(source, sourceGlobal, static_cast<HumanBone>(b)) * 1.5f;
    EXPECT_LT(glm::length(expected - Pos(target, r.global, static_cast<HumanBone>(b))), 1e-4f)
        << HumanBoneName(static_cast<HumanBone>(b));
  }
}

TEST(BaseRetarget, APoseTargetTakesTheTPoseOfATPoseSource) {
  Character source = Build({});
  SyntheticHumanoidOptions aPose;
  aPose.armDownDegrees = 40.0f;
  Character target = Build(aPose);
  Result r = Retarget(source, target, source.restLocal);
  glm::vec3 arm = Pos(target, r.global, HumanBone::kLeftHand) - Pos(target, r.global, HumanBone::kLeftUpperArm);
  EXPECT_NEAR(arm.y, 0.0f, 1e-4f);
  EXPECT_GT(arm.x, 0.5f);
}

TEST(BaseRetarget, DifferentJointAxesGiveTheSamePositions) {
  Character source = Build({});
  SyntheticHumanoidOptions twisted;
  twisted.jointAxisTwistDegrees = 35.0f;
  Character target = Build(twisted);
  std::vector<Transform> pose = SomePose(source);
  Result r = Retarget(source, target, pose);
  std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
  ASSERT_OK(ComputeGlobalMatrices(source.skeleton, pose, sourceGlobal));
  for (int b = 0; b < kHumanBoneCount; ++b) {
    HumanBone bone = static_cast<HumanBone>(b);
    EXPECT_LT(glm::length(Pos(source, sourceGlobal, bone) - Pos(target, r.global, bone)), 1e-4f)
        << HumanBoneName(bone);
  }
}

TEST(BaseRetarget, TwistBonesBetweenCanonicalJointsAreSpanned) {
  Character source = Build({});
  SyntheticHumanoidOptions withTwist;
  withTwist.withTwistBones = true;
  Character target = Build(withTwist);
  std::vector<Transform> pose = SomePose(source);
  Result r = Retarget(source, target, pose);
  std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
  ASSERT_OK(ComputeGlobalMatrices(source.skeleton, pose, sourceGlobal));
  for (HumanBone bone : {HumanBone::kLeftLowerArm, HumanBone::kLeftHand, HumanBone::kRightHand}) {
    EXPECT_LT(glm::length(Pos(source, sourceGlobal, bone) - Pos(target, r.global, bone)), 1e-4f)
        << HumanBoneName(bone);
  }
}

TEST(BaseRetarget, LongerLegsScaleTheRootByTheHipsRatio) {
  Character source = Build({});
  SyntheticHumanoidOptions longLegs;
  longLegs.legLengthFactor = 1.3f;
  Character target = Build(longLegs);
  std::vector<Transform> pose = source.restLocal;
  pose[source.humanoid[HumanBone::kHips]].translation += glm::vec3(0.5f, -0.1f, 0.0f);
  Result r = Retarget(source, target, pose);
  const float ratio = target.hipsHeight / source.hipsHeight;
  glm::vec3 hips = Pos(target, r.global, HumanBone::kHips);
  EXPECT_NEAR(hips.x, 0.5f * ratio, 1e-5f);
  EXPECT_NEAR(hips.y, (source.hipsHeight - 0.1f) * ratio, 1e-5f);
}

TEST(BaseRetarget, ValidateListsEveryBadField) {
  BaseRetarget stage;
  Status st = stage.Validate();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("source is null"), std::string::npos);
  EXPECT_NE(st.message().find("target is null"), std::string::npos);
  EXPECT_NE(st.message().find("map is null"), std::string::npos);
  Character c = Build({});
  auto map = BuildBaseRetargetMap(c, c);
  ASSERT_OK(map);
  std::vector<glm::mat4> tooFew(3);
  std::vector<Transform> local(c.skeleton.jointCount());
  std::vector<glm::mat4> global(c.skeleton.jointCount() - 1);
  stage.source = &c;
  stage.target = &c;
  stage.map = &*map;
  stage.sourceGlobalWorld = tooFew;
  stage.targetLocalOut = Span<Transform>(local);
  stage.targetGlobalWorldOut = Span<glm::mat4>(global);
  st = stage.Run();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("sourceGlobalWorld has 3 matrices"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("targetGlobalWorldOut has the wrong size"), std::string::npos);
}

}  // namespace
}  // namespace egomap
