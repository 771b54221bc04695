// Contact preservation on our own contact motions (issue 3): the performer's hand over the mouth,
// on top of the head, on the belly, on the opposite shoulder and crossed forearms, retargeted onto
// the Table 1 characters (child, alien, woman), egocentric against the baseline.
//
// Contact error (metrics.h): where a source hand joint is near an element, the change of the
// height-normalised gap between the hand (the sphere closing the forearm capsule) and that element
// on the target (docs/choices.md "Contact error"); the joint-centre version is printed beside it.
// It is measured on the key frames, where the source hand is within 1 cm of its closest approach
// in the clip (the touch itself).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>

#include "egomap/character.h"
#include "egomap/geometry.h"
#include "egomap/io.h"
#include "egomap/metrics.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

Asset LoadAssetFileOrDie(const std::string& path) {
  auto bytes = test::ReadBytes(path);
  auto asset = LoadAsset(bytes, {});
  EXPECT_TRUE(asset.ok()) << path << ": " << asset.message();
  return asset.ok() ? *asset : Asset();
}

struct Summary {
  float keyHandContactError = 0.0f;  // max over the key frames of both hands (surface gap)
  float keyCentreContactError = 0.0f;  // the same with joint centres (metrics.h), for comparison
  float keyTrunkPenetration = 0.0f;  // metres, added by retargeting, key frames
  float keyCapsulePenetration = 0.0f;
  int keyFrames = 0;
  int forearmOrderFlips = 0;  // key frames where the forearms' front/back order differs
};

// Which forearm is in front (along the body's forward) where the two forearm axes are closest.
float ForearmOrder(const PosedSurface& s, const glm::vec3& forward) {
  const SurfaceCapsule& l = s.capsules[Index(LimbSegment::kLeftLowerArm)];
  const SurfaceCapsule& r = s.capsules[Index(LimbSegment::kRightLowerArm)];
  SegmentPair p = ClosestPointsBetweenSegments(l.startWorld, l.endWorld, r.startWorld, r.endWorld);
  return glm::dot(p.pointFirst - p.pointSecond, forward);
}

Summary Measure(const Character& source, const AnimationClip& clip, const Character& target,
                RetargetMode mode, RetargetOptions options = {}) {
  options.mode = mode;
  auto r = Retargeter::Create(source, target, options);
  EXPECT_TRUE(r.ok()) << r.message();
  FrameEvaluator evaluator(source, target);
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  struct Frame {
    FrameContactMetrics m;
    float sourceOrder, targetOrder;
  };
  std::vector<Frame> frames;
  for (int f = 0; f < clip.frameCount(); ++f) {
    EXPECT_TRUE(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal).ok());
    Status st = (*r)->Retarget(sourceLocal, targetLocal);
    EXPECT_TRUE(st.ok()) << st.message();
    Frame fr;
    EXPECT_TRUE(evaluator.Measure(sourceLocal, targetLocal, &fr.m).ok());
    fr.sourceOrder = ForearmOrder(evaluator.sourceSurface(), source.forwardWorld);
    fr.targetOrder = ForearmOrder(evaluator.targetSurface(), target.forwardWorld);
    frames.push_back(fr);
  }
  Summary s;
  for (int hand : {1, 3}) {
    float closest = 1e30f;
    for (const Frame& fr : frames)
      if (fr.m.inContact[hand]) closest = std::min(closest, fr.m.sourceDistance[hand]);
    for (const Frame& fr : frames) {
      if (!fr.m.inContact[hand] || fr.m.sourceDistance[hand] > closest + 0.01f) continue;
      ++s.keyFrames;
      s.keyHandContactError = std::max(s.keyHandContactError, fr.m.contactError[hand]);
      s.keyCentreContactError = std::max(s.keyCentreContactError, fr.m.centreContactError[hand]);
      s.keyTrunkPenetration = std::max(s.keyTrunkPenetration, fr.m.trunkPenetration);
      s.keyCapsulePenetration = std::max(s.keyCapsulePenetration, fr.m.capsulePenetration);
      // Only where the forearms are clearly one in front of the other in the source.
      if (std::fabs(fr.sourceOrder) > 0.02f && (fr.sourceOrder > 0) != (fr.targetOrder > 0))
        ++s.forearmOrderFlips;
    }
  }
  return s;
}

struct Case {
  const char* motion;
  // Bound on the egocentric key-frame contact error (share of the target height). 1 % is the
  // goal of issue 3; the looser bounds are the measured state of the method on the cases it does
  // not reach yet (written on issue 3), kept so that a regression still fails.
  std::map<std::string, float> contactBound;
  float penetrationBound;  // metres
};

class ContactAssets : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const char* name : {"child", "alien", "woman"}) {
      Asset t = LoadAssetFileOrDie(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
      auto c = BuildCharacter(t, {});
      ASSERT_TRUE(c.ok()) << c.message();
      targets_[name] = *c;
    }
  }
  static std::map<std::string, Character> targets_;
};
std::map<std::string, Character> ContactAssets::targets_;

void CheckMotion(const Case& c, const std::map<std::string, Character>& targets,
                 std::map<std::string, bool>* baselineFailed) {
  Asset m = LoadAssetFileOrDie(test::SourcePath(std::string("assets/motions/") + c.motion + ".glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  for (const auto& [name, target] : targets) {
    Summary e = Measure(*source, m.clips[0], target, RetargetMode::kEgocentric);
    Summary b = Measure(*source, m.clips[0], target, RetargetMode::kBaseline);
    std::printf("%-26s %-6s contact ego %.4f base %.4f (centres ego %.4f base %.4f) | penetration "
                "trunk ego %.3f base %.3f, capsules ego %.3f base %.3f | forearm order flips ego %d "
                "base %d\n",
                c.motion, name.c_str(), e.keyHandContactError, b.keyHandContactError,
                e.keyCentreContactError, b.keyCentreContactError,
                e.keyTrunkPenetration, b.keyTrunkPenetration, e.keyCapsulePenetration,
                b.keyCapsulePenetration, e.forearmOrderFlips, b.forearmOrderFlips);
    ASSERT_GT(e.keyFrames, 0) << c.motion << " " << name;
    const float bound = c.contactBound.count(name) ? c.contactBound.at(name) : 0.01f;
    EXPECT_LT(e.keyHandContactError, bound) << c.motion << " onto " << name;
    EXPECT_LT(e.keyTrunkPenetration, c.penetrationBound) << c.motion << " onto " << name;
    EXPECT_LT(e.keyCapsulePenetration, c.penetrationBound) << c.motion << " onto " << name;
    EXPECT_EQ(e.forearmOrderFlips, 0) << c.motion << " onto " << name;
    if (b.keyHandContactError > 0.01f || b.keyTrunkPenetration > 0.01f ||
        b.keyCapsulePenetration > 0.01f || b.forearmOrderFlips > 0)
      (*baselineFailed)[name] = true;
  }
}

TEST_F(ContactAssets, HandsKeepTheirContactsAndTheBaselineDoesNot) {
  const Case cases[] = {
      {"hand_over_mouth", {}, 0.01f},
      {"hands_on_head", {}, 0.01f},
      {"hands_on_belly", {}, 0.01f},
      {"hand_on_opposite_shoulder", {{"child", 0.015f}}, 0.01f},
      {"arms_crossed", {{"child", 0.018f}}, 0.03f},
  };
  std::map<std::string, bool> baselineFailed;
  for (const Case& c : cases) CheckMotion(c, targets_, &baselineFailed);
  for (const auto& [name, target] : targets_)
    EXPECT_TRUE(baselineFailed[name]) << "the baseline passes every check on " << name;
}

// docs/choices.md "Trunk clearance": the child's thick upper arm folded across its narrow chest
// sinks into it without the clearance (1.5 cm); with it (the default) it sinks under 1 cm, and
// the hand keeps its contact better than without and than the baseline.
TEST_F(ContactAssets, TrunkClearanceKeepsTheChildsArmOutOfItsChest) {
  Asset m = LoadAssetFileOrDie(test::SourcePath("assets/motions/hand_on_opposite_shoulder.glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  const Character& child = targets_.at("child");
  RetargetOptions noClearance;
  noClearance.trunkClearance = false;
  const Summary on = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric);
  const Summary off = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric, noClearance);
  const Summary base = Measure(*source, m.clips[0], child, RetargetMode::kBaseline);
  std::printf("trunk clearance on the child: penetration %.4f (off %.4f), contact %.4f (off %.4f, "
              "baseline %.4f)\n",
              on.keyTrunkPenetration, off.keyTrunkPenetration, on.keyHandContactError,
              off.keyHandContactError, base.keyHandContactError);
  EXPECT_GT(off.keyTrunkPenetration, 0.01f);
  EXPECT_LT(on.keyTrunkPenetration, 0.01f);
  EXPECT_LT(on.keyCapsulePenetration, 0.01f);
  EXPECT_LT(on.keyHandContactError, off.keyHandContactError);
  EXPECT_LT(on.keyHandContactError, base.keyHandContactError);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// METHOD.md section 8 identity on whole clips: source = target gives the source motion back.
TEST(ContactAssetsIdentity, PerformerOntoItselfGivesEveryClipBack) {
  for (const char* motion : {"hands_on_belly", "arms_crossed", "sitting_hands_on_knees"}) {
    Asset m = LoadAssetFileOrDie(test::SourcePath(std::string("assets/motions/") + motion + ".glb"));
    ASSERT_FALSE(m.clips.empty());
    auto c = BuildCharacter(m, {});
    ASSERT_TRUE(c.ok()) << c.message();
    auto r = Retargeter::Create(*c, *c, {});
    ASSERT_TRUE(r.ok()) << r.message();
    std::vector<Transform> in(c->skeleton.jointCount()), out(c->skeleton.jointCount());
    std::vector<glm::mat4> gIn(in.size()), gOut(in.size());
    float worst = 0.0f;
    for (int f = 0; f < m.clips[0].frameCount(); ++f) {
      ASSERT_OK(SampleClip(c->skeleton, m.clips[0], f / m.clips[0].frameRate, in));
      ASSERT_OK((*r)->Retarget(in, out));
      ASSERT_OK(ComputeGlobalMatrices(c->skeleton, in, gIn));
      ASSERT_OK(ComputeGlobalMatrices(c->skeleton, out, gOut));
      for (int b = 0; b < kHumanBoneCount; ++b) {
        int j = c->resolvedJoint[b];
        worst = std::max(worst, AngleOf(glm::inverse(RotationOf(gIn[j])) * RotationOf(gOut[j])));
      }
    }
    EXPECT_LT(worst, 1e-4f) << motion;
  }
}

}  // namespace
}  // namespace egomap
