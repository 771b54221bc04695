// The reach lean (engine/reach_lean.h, docs/choices.md "Reach lean"): the angle against a
// hand-computed one, the rate limit, and on retargeted clips: a short-armed body sitting with its
// hands on its knees keeps contacts with the lean that it loses without, a body whose forearms
// rest on its thighs upright keeps them there, and source = target never leans.
#include "engine/reach_lean.h"

#include <gtest/gtest.h>

#include <cmath>

#include "egomap/body_sweep.h"
#include "egomap/generator.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

// Pivot at the origin, left = +X, shoulder 0.5 m above it, hand target 0.6 m in front of the
// pivot. Turned by a, the shoulder is at (0, 0.5 cos a, 0.5 sin a), so |target - shoulder|^2 =
// 0.61 - 0.6 sin a. With the allowed distance 0.97 x reach = 0.7 m: sin a = 0.2.
ReachLean SimpleLean() {
  ReachLean lean;
  lean.pivotWorld = glm::vec3(0.0f);
  lean.leftWorld = glm::vec3(1.0f, 0.0f, 0.0f);
  ReachLeanArm& arm = lean.arms[0];
  arm.shoulderWorld = glm::vec3(0.0f, 0.5f, 0.0f);
  arm.handTargetWorld = glm::vec3(0.0f, 0.0f, 0.6f);
  arm.reach = 0.7f / kLeanExtension;
  arm.sourceExtension = 0.5f;
  arm.legShare = 1.0f;
  return lean;  // arms[1] has no reach: it asks for nothing
}

TEST(ReachLean, AngleIsTheSmallestTurnThatReaches) {
  ReachLean lean = SimpleLean();
  EXPECT_NEAR(lean.Angle(), std::asin(0.2f), 1e-5f);
  // The leg share scales it; the other arm alone gives the same.
  lean.arms[0].legShare = 0.5f;
  EXPECT_NEAR(lean.Angle(), 0.5f * std::asin(0.2f), 1e-5f);
  std::swap(lean.arms[0], lean.arms[1]);
  EXPECT_NEAR(lean.Angle(), 0.5f * std::asin(0.2f), 1e-5f);
}

TEST(ReachLean, NoTurnWithinReachOrForAStraightSourceArm) {
  ReachLean lean = SimpleLean();
  // 0.781 m from the shoulder: within 0.97 x reach = 0.8 m.
  lean.arms[0].reach = 0.8f / kLeanExtension;
  EXPECT_EQ(lean.Angle(), 0.0f);
  // The source's own arm as extended as the target needs (0.781 / 0.7 x 0.97 of the reach): none.
  lean = SimpleLean();
  lean.arms[0].sourceExtension = std::sqrt(0.61f) / lean.arms[0].reach;
  EXPECT_EQ(lean.Angle(), 0.0f);
  lean.arms[0].legShare = 0.0f;
  lean.arms[0].sourceExtension = 0.5f;
  EXPECT_EQ(lean.Angle(), 0.0f);
}

// Upright the target is 0.781 m from the shoulder. With the reach 0.781 / 1.045 it lies 4.5 %
// beyond it, halfway through the 3-6 % band: half the turn that brings it within 0.97 x reach
// (sin a = (0.61 - (0.97 x reach)^2) / 0.6). Within 3 % of the reach: no turn at all.
TEST(ReachLean, TargetsJustBeyondTheReachLeanLess) {
  ReachLean lean = SimpleLean();
  const float upright = std::sqrt(0.61f);
  float reach = upright / 1.045f;
  lean.arms[0].reach = reach;
  const float allowed = kLeanExtension * reach;
  EXPECT_NEAR(lean.Angle(), 0.5f * std::asin((0.61f - allowed * allowed) / 0.6f), 1e-4f);
  lean.arms[0].reach = upright / 1.029f;
  EXPECT_EQ(lean.Angle(), 0.0f);
  lean.arms[0].reach = upright / 1.061f;
  reach = lean.arms[0].reach;
  EXPECT_NEAR(lean.Angle(),
              std::asin((0.61f - kLeanExtension * reach * kLeanExtension * reach) / 0.6f), 1e-5f);
}

TEST(ReachLean, OutOfReachTakesTheClosestTurn) {
  // Target 3 m ahead: every turn up to 90 degrees comes closer; the largest allowed is closest.
  ReachLean lean = SimpleLean();
  lean.arms[0].handTargetWorld = glm::vec3(0.0f, 0.0f, 3.0f);
  EXPECT_NEAR(lean.Angle(), lean.maxAngle, 1e-5f);
  // Target straight above the shoulder: turning only takes the shoulder away; no turn.
  lean.arms[0].handTargetWorld = glm::vec3(0.0f, 3.0f, 0.0f);
  EXPECT_EQ(lean.Angle(), 0.0f);
}

TEST(ReachLean, TurnsAtMostItsRate) {
  ReachLeanState state;
  EXPECT_EQ(StepReachLean(0.3f, 1.0f / 30.0f, &state), 0.3f);  // first frame: as wanted
  const float step = kLeanRadiansPerSecond / 30.0f;
  EXPECT_NEAR(StepReachLean(0.0f, 1.0f / 30.0f, &state), 0.3f - step, 1e-7f);
  EXPECT_NEAR(StepReachLean(0.0f, 1.0f / 30.0f, &state), 0.3f - 2 * step, 1e-7f);
  EXPECT_NEAR(StepReachLean(0.3f - 2 * step + 1e-4f, 1.0f / 30.0f, &state),
              0.3f - 2 * step + 1e-4f, 1e-7f);
  // Not finite: toward none.
  EXPECT_NEAR(StepReachLean(std::nanf(""), 1.0f / 30.0f, &state), 0.3f - 3 * step + 1e-4f, 1e-6f);
  ReachLeanState fresh;
  EXPECT_EQ(StepReachLean(std::nanf(""), 1.0f / 30.0f, &fresh), 0.0f);
}

// The seated thigh's rise (RaiseThighsToReach) is ReachLean::Angle() with the hip as the pivot:
// hip at the origin, left = +X, shoulder 0.5 m above the hip, the hand's target on the thigh
// 0.3 m in front of it. The thigh turned knee-up by a (angleAxis(-a, left)) puts the target at
// (0, 0.3 sin a, 0.3 cos a), |target - shoulder|^2 = 0.34 - 0.3 sin a; with the allowed distance
// 0.97 x reach = 0.5 m: sin a = 0.3, as for the shoulder turned forward by a about the hip.
TEST(ReachLean, ThighRiseIsTheLeanAboutTheHip) {
  ReachLean raise;
  raise.pivotWorld = glm::vec3(0.0f);
  raise.leftWorld = glm::vec3(1.0f, 0.0f, 0.0f);
  raise.maxAngle = kRaiseMaxAngle;
  ReachLeanArm& arm = raise.arms[0];
  arm.shoulderWorld = glm::vec3(0.0f, 0.5f, 0.0f);
  arm.handTargetWorld = glm::vec3(0.0f, 0.0f, 0.3f);
  arm.reach = 0.5f / kLeanExtension;
  arm.sourceExtension = 0.5f;
  arm.legShare = 1.0f;
  const float a = raise.Angle();
  EXPECT_NEAR(a, std::asin(0.3f), 1e-5f);
  const glm::vec3 raised = glm::angleAxis(-a, raise.leftWorld) * arm.handTargetWorld;
  EXPECT_NEAR(raised.y, 0.3f * 0.3f, 1e-5f);  // knee up
  EXPECT_NEAR(glm::length(raised - arm.shoulderWorld), 0.5f, 1e-5f);
  // Beyond what 60 degrees give (the target 3 m ahead): the largest rise, the closest.
  arm.handTargetWorld = glm::vec3(0.0f, 0.0f, 3.0f);
  EXPECT_NEAR(raise.Angle(), kRaiseMaxAngle, 1e-5f);
}

// On by default, off in the paper's plain method (PaperOptions).
TEST(ReachLean, OnByDefaultOffInThePaperMethod) {
  EXPECT_TRUE(RetargetOptions().reachLean);
  RetargetOptions paper;
  paper.paper = true;
  EXPECT_FALSE(PaperOptions(paper).reachLean);
  EXPECT_TRUE(PaperOptions(RetargetOptions()).reachLean);
}

struct Motion {
  Asset asset;
  Character character;
};
Motion LoadMotion(const char* name) {
  Motion m;
  m.asset = test::LoadFile(test::SourcePath(std::string("assets/motions/") + name + ".glb"));
  auto c = BuildCharacter(m.asset, {});
  EXPECT_TRUE(c.ok()) << c.message();
  if (c.ok()) m.character = *c;
  return m;
}

// sitting_hands_on_knees onto a body of the sweep, with and without the lean: the skin contacts
// kept (egocentric, and the baseline's).
struct SittingKept {
  int withLean = 0, without = 0, baseline = 0, measured = 0;
};
SittingKept ScoreSitting(const std::string& bodyName) {
  SittingKept out;
  Motion m = LoadMotion("sitting_hands_on_knees");
  EXPECT_FALSE(m.asset.clips.empty());
  if (m.asset.clips.empty()) return out;
  auto clip = PrepareSweepClip("sitting_hands_on_knees", m.character, &m.asset,
                               m.asset.clips[0], 3);
  EXPECT_TRUE(clip.ok()) << clip.message();
  const std::vector<SweepBody> bodies = SweepBodies(3);
  const SweepBody* body = nullptr;
  for (const SweepBody& b : bodies)
    if (b.name == bodyName) body = &b;
  EXPECT_NE(body, nullptr) << bodyName;
  if (!clip.ok() || body == nullptr) return out;
  auto asset = GenerateCharacter(body->measurements, GeneratorOptions{body->name});
  EXPECT_TRUE(asset.ok()) << asset.message();
  auto target = BuildCharacter(*asset, {});
  EXPECT_TRUE(target.ok()) << target.message();
  auto surface = ContactSurface::Create(*target, &*asset);
  EXPECT_TRUE(surface.ok()) << surface.message();
  if (!surface.ok()) return out;
  RetargetOptions withLean, without;
  without.reachLean = false;
  auto leaned = ScoreSweepTarget(*clip, *target, &*surface, {}, withLean);
  auto upright = ScoreSweepTarget(*clip, *target, &*surface, {}, without);
  EXPECT_TRUE(leaned.ok() && upright.ok());
  if (!leaned.ok() || !upright.ok()) return out;
  out.withLean = leaned->egocentric.skin.kept;
  out.without = upright->egocentric.skin.kept;
  out.baseline = leaned->baseline.skin.kept;
  out.measured = leaned->egocentric.skin.measured;
  std::printf("sitting_hands_on_knees onto %s: kept %d of %d with the lean, %d without, baseline %d\n",
              bodyName.c_str(), out.withLean, out.measured, out.without, out.baseline);
  return out;
}

// shortArms_00 (arms 0.45 m against a hand target 0.62 m from the shoulder): with the lean its
// hands and forearms reach the thighs on the skin, without it none does (measured: 37 of 60
// contacts against 0; the baseline keeps 0).
TEST(ReachLean, ShortArmedBodyReachesItsKneesWithTheLeanOnly) {
  const SittingKept k = ScoreSitting("shortArms_00");
  ASSERT_GT(k.measured, 40);
  EXPECT_GE(k.withLean, k.measured / 2);
  EXPECT_LE(k.without, k.measured / 10);
  EXPECT_GE(k.withLean, k.baseline);
}

// child_02: the straight arm ends 1-2 % of the reach short of the hand target, and the forearms
// rest on the thighs (56 of 60 contacts kept upright). A lean there bent the arms and lifted the
// forearms off (30 of 60); the lean leaves it upright.
TEST(ReachLean, ForearmsRestingOnTheThighsStayThere) {
  const SittingKept k = ScoreSitting("child_02");
  ASSERT_GT(k.measured, 40);
  EXPECT_GE(k.without, k.measured * 9 / 10);
  EXPECT_GE(k.withLean, k.without);
}

// A trunk long for the legs (toddler, stocky): no lean within its rate brings the shoulders near
// the hand targets on the seated thighs (the lean reaches 21 degrees in the 1.5 s the hands rest
// on the knees), and before the thighs rose the egocentric hands kept none of toddler_01's 60
// contacts and 6 of stocky_02's (the baseline none). Measured with the rise: 29 and 25.
TEST(ReachLean, SeatedThighsRiseToTheHandsOfALongTrunk) {
  const SittingKept toddler = ScoreSitting("toddler_01");
  ASSERT_GT(toddler.measured, 40);
  EXPECT_GE(toddler.withLean, 25);
  EXPECT_GT(toddler.withLean, toddler.baseline);
  const SittingKept stocky = ScoreSitting("stocky_02");
  ASSERT_GT(stocky.measured, 40);
  EXPECT_GE(stocky.withLean, 20);
  EXPECT_GT(stocky.withLean, stocky.baseline);
}

// Source = target: the source arm's own extension bounds the target's, so nothing leans and the
// clip is bit for bit the one without the lean.
TEST(ReachLean, SourceEqualsTargetNeverLeans) {
  Motion m = LoadMotion("sitting_hands_on_knees");
  ASSERT_FALSE(m.asset.clips.empty());
  RetargetOptions without;
  without.reachLean = false;
  auto a = Retargeter::Create(m.character, m.character, {});
  auto b = Retargeter::Create(m.character, m.character, without);
  ASSERT_TRUE(a.ok() && b.ok());
  const AnimationClip& clip = m.asset.clips[0];
  std::vector<Transform> source(m.character.skeleton.jointCount()),
      outA(source.size()), outB(source.size());
  const int frames = clip.frameCount();
  ASSERT_GT(frames, 100);
  for (int f = 0; f < frames; ++f) {
    ASSERT_TRUE(SampleClip(m.character.skeleton, clip, f / clip.frameRate, source).ok());
    ASSERT_TRUE((*a)->Retarget(source, outA, 1.0f / clip.frameRate).ok());
    ASSERT_TRUE((*b)->Retarget(source, outB, 1.0f / clip.frameRate).ok());
    for (size_t j = 0; j < source.size(); ++j) {
      ASSERT_EQ(outA[j].rotation, outB[j].rotation) << "frame " << f << " joint " << j;
      ASSERT_EQ(outA[j].translation, outB[j].translation) << "frame " << f << " joint " << j;
    }
  }
}

}  // namespace
}  // namespace egomap
