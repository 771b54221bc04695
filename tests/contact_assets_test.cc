// Contact preservation on our own contact motions: the performer's hand over the mouth,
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
#include "engine/geometry.h"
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
  float keyHandContactError = 0.0f;    // max over the key frames of both hands (surface gap)
  float keyCentreContactError = 0.0f;  // the same with joint centres (metrics.h), for comparison
  float keyTrunkPenetration = 0.0f;    // metres, added by retargeting, key frames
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
  // The hand measured as the method maps it: the wrist sphere, or with the effector extent the
  // hand's own extent toward the element.
  ContactMetricsOptions metricsOptions;
  metricsOptions.effectorExtent = options.effectorExtent;
  FrameEvaluator evaluator(source, target, metricsOptions);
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

// The bounds on every case: the egocentric key-frame contact error within 1 %
// of the target height, the penetrations added by retargeting within 1 cm.
constexpr float kContactBound = 0.01f;
constexpr float kPenetrationBound = 0.01f;

class ContactAssets : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const char* name : {"child", "alien", "woman"}) {
      Asset t =
          LoadAssetFileOrDie(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
      auto c = BuildCharacter(t, {});
      ASSERT_TRUE(c.ok()) << c.message();
      targets_[name] = *c;
    }
  }
  static std::map<std::string, Character> targets_;
};
std::map<std::string, Character> ContactAssets::targets_;

void CheckMotion(const char* motion, const std::map<std::string, Character>& targets,
                 std::map<std::string, bool>* baselineFailed, const RetargetOptions& options = {}) {
  Asset m = LoadAssetFileOrDie(test::SourcePath(std::string("assets/motions/") + motion + ".glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  for (const auto& [name, target] : targets) {
    Summary e = Measure(*source, m.clips[0], target, RetargetMode::kEgocentric, options);
    Summary b = Measure(*source, m.clips[0], target, RetargetMode::kBaseline, options);
    std::printf(
        "%-26s %-6s contact ego %.4f base %.4f (centres ego %.4f base %.4f) | penetration "
        "trunk ego %.3f base %.3f, capsules ego %.3f base %.3f | forearm order flips ego %d "
        "base %d\n",
        motion, name.c_str(), e.keyHandContactError, b.keyHandContactError, e.keyCentreContactError,
        b.keyCentreContactError, e.keyTrunkPenetration, b.keyTrunkPenetration,
        e.keyCapsulePenetration, b.keyCapsulePenetration, e.forearmOrderFlips, b.forearmOrderFlips);
    ASSERT_GT(e.keyFrames, 0) << motion << " " << name;
    EXPECT_LT(e.keyHandContactError, kContactBound) << motion << " onto " << name;
    EXPECT_LT(e.keyTrunkPenetration, kPenetrationBound) << motion << " onto " << name;
    EXPECT_LT(e.keyCapsulePenetration, kPenetrationBound) << motion << " onto " << name;
    EXPECT_EQ(e.forearmOrderFlips, 0) << motion << " onto " << name;
    if (b.keyHandContactError > 0.01f || b.keyTrunkPenetration > 0.01f ||
        b.keyCapsulePenetration > 0.01f || b.forearmOrderFlips > 0)
      (*baselineFailed)[name] = true;
  }
}

TEST_F(ContactAssets, HandsKeepTheirContactsAndTheBaselineDoesNot) {
  const char* motions[] = {"hand_over_mouth", "hands_on_head", "hands_on_belly",
                           "hand_on_opposite_shoulder", "arms_crossed"};
  std::map<std::string, bool> baselineFailed;
  for (const char* motion : motions) CheckMotion(motion, targets_, &baselineFailed);
  for (const auto& [name, target] : targets_)
    EXPECT_TRUE(baselineFailed[name]) << "the baseline passes every check on " << name;
}

// docs/choices.md "Trunk clearance": the child's thick upper arm folded across its narrow chest
// sinks into it without the clearance (1.5 cm); with it (the default) it sinks under 0.5 cm, and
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
  std::printf(
      "trunk clearance on the child: penetration %.4f (off %.4f), contact %.4f (off %.4f, "
      "baseline %.4f)\n",
      on.keyTrunkPenetration, off.keyTrunkPenetration, on.keyHandContactError,
      off.keyHandContactError, base.keyHandContactError);
  EXPECT_GT(off.keyTrunkPenetration, 0.01f);
  EXPECT_LT(on.keyTrunkPenetration, 0.005f);
  EXPECT_LT(on.keyCapsulePenetration, 0.01f);
  EXPECT_LT(on.keyHandContactError, off.keyHandContactError);
  EXPECT_LT(on.keyHandContactError, base.keyHandContactError);
}

// docs/choices.md "Arm pair refinement": the appendix child's folded arms (5 cm upper arms on a
// 1.2 m body, each hand on the other upper arm) miss the bounds when each arm is solved alone
// (measured 1.50 % contact, 1.8 cm into the trunk, 1.5 cm forearm into forearm); refined
// together they meet them.
TEST_F(ContactAssets, ArmPairRefinementFoldsTheChildsArms) {
  Asset m = LoadAssetFileOrDie(test::SourcePath("assets/motions/arms_crossed.glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  const Character& child = targets_.at("child");
  RetargetOptions alone;
  alone.armPair = false;
  const Summary on = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric);
  const Summary off = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric, alone);
  std::printf(
      "arm pair on the child's folded arms: contact %.4f (off %.4f), trunk %.4f (off "
      "%.4f), capsules %.4f (off %.4f)\n",
      on.keyHandContactError, off.keyHandContactError, on.keyTrunkPenetration,
      off.keyTrunkPenetration, on.keyCapsulePenetration, off.keyCapsulePenetration);
  EXPECT_GT(off.keyHandContactError, kContactBound);
  EXPECT_GT(off.keyTrunkPenetration, kPenetrationBound);
  EXPECT_GT(off.keyCapsulePenetration, kPenetrationBound);
  EXPECT_LT(on.keyHandContactError, kContactBound);
  EXPECT_LT(on.keyTrunkPenetration, kPenetrationBound);
  EXPECT_LT(on.keyCapsulePenetration, kPenetrationBound);
  EXPECT_EQ(on.forearmOrderFlips, 0);
}

// docs/choices.md "Contact anchoring": the child's hand on its opposite shoulder, blended from ~60
// candidates, sinks 1.5 % of its height off its contact without the anchor; with it (the
// default) the touched element's own candidate gives the distance and the contact holds to 1 %.
TEST_F(ContactAssets, ContactAnchorKeepsTheChildsHandOnItsShoulder) {
  Asset m = LoadAssetFileOrDie(test::SourcePath("assets/motions/hand_on_opposite_shoulder.glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  const Character& child = targets_.at("child");
  RetargetOptions noAnchor;
  noAnchor.contactAnchor = false;
  const Summary on = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric);
  const Summary off = Measure(*source, m.clips[0], child, RetargetMode::kEgocentric, noAnchor);
  std::printf("contact anchor on the child: contact %.4f (off %.4f)\n", on.keyHandContactError,
              off.keyHandContactError);
  EXPECT_LT(on.keyHandContactError, 0.01f);
  EXPECT_GT(off.keyHandContactError, 0.012f);
}

// docs/choices.md "Passes": the alien's knees reference each other's thighs. Re-posed fully, each
// pass moves both knees to where the other one was, overshooting by the same amount, so odd pass
// counts leave the thighs 1.3-1.4 cm inside each other and even ones do not. Half steps (the
// default passStep) converge: no pass count penetrates.
TEST_F(ContactAssets, PassesDoNotAlternate) {
  Asset m = LoadAssetFileOrDie(test::SourcePath("assets/motions/hand_over_mouth.glb"));
  ASSERT_FALSE(m.clips.empty());
  auto source = BuildCharacter(m, {});
  ASSERT_TRUE(source.ok()) << source.message();
  const Character& alien = targets_.at("alien");
  auto maxCapsulePenetration = [&](int passes, float passStep) {
    RetargetOptions options;
    options.passes = passes;
    options.passStep = passStep;
    auto r = Retargeter::Create(*source, alien, options);
    EXPECT_TRUE(r.ok()) << r.message();
    FrameEvaluator evaluator(*source, alien);
    std::vector<Transform> sourceLocal(source->skeleton.jointCount());
    std::vector<Transform> targetLocal(alien.skeleton.jointCount());
    float worst = 0.0f;
    for (int f = 0; f < m.clips[0].frameCount(); f += 2) {
      EXPECT_OK(SampleClip(source->skeleton, m.clips[0], f / m.clips[0].frameRate, sourceLocal));
      EXPECT_OK((*r)->Retarget(sourceLocal, targetLocal));
      FrameContactMetrics metrics;
      EXPECT_OK(evaluator.Measure(sourceLocal, targetLocal, &metrics));
      worst = std::max(worst, metrics.capsulePenetration);
    }
    return worst;
  };
  const float fullThree = maxCapsulePenetration(3, 1.0f);
  std::printf("alien capsule penetration: passes 3 full steps %.4f", fullThree);
  EXPECT_GT(fullThree, 0.01f);  // the alternation the default avoids
  for (int passes = 2; passes <= 4; ++passes) {
    const float halfSteps = maxCapsulePenetration(passes, 0.5f);
    std::printf(", %d passes %.4f", passes, halfSteps);
    EXPECT_LT(halfSteps, 0.002f) << passes << " passes";
  }
  std::printf("\n");
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// METHOD.md section 8 identity on whole clips: source = target gives the source motion back.
TEST(ContactAssetsIdentity, PerformerOntoItselfGivesEveryClipBack) {
  for (const char* motion : {"hands_on_belly", "arms_crossed", "sitting_hands_on_knees"}) {
    Asset m =
        LoadAssetFileOrDie(test::SourcePath(std::string("assets/motions/") + motion + ".glb"));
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
