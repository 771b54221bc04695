// The body sweep's CI subset (docs/evaluation.md "Body sweep"; the whole sweep is `egomap sweep`,
// run by scripts/results): the first body of every class and two real characters, every shipped
// contact motion, contacts measured on the skin on every third frame, egocentric and baseline.
//
// What it asserts is what holds today, so that it cannot get worse unnoticed: the measured floors
// below (kept fractions rounded down to the percent) and, on every generated body, egocentric
// keeping at least as many contacts as the baseline. The acceptance bounds of the method
// (>= 95 % kept overall, >= 90 % on every class, never below the baseline on any body) are the
// TARGET; they are printed, not asserted, because they do not hold yet.
#include "egomap/body_sweep.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "egomap/generator.h"
#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

constexpr int kStride = 3;

struct Motion {
  Asset asset;
  Character character;
  SweepClip sweep;
};

class BodySweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    motions_ = new std::vector<Motion>();
    for (const std::string& name : MotionNames()) {
      auto asset = LoadAsset(test::ReadBytes(test::SourcePath("assets/motions/" + name + ".glb")), {});
      ASSERT_TRUE(asset.ok()) << name << ": " << asset.message();
      motions_->push_back(Motion{*asset, {}, {}});
    }
    for (Motion& m : *motions_) {
      auto character = BuildCharacter(m.asset, {});
      ASSERT_TRUE(character.ok()) << character.message();
      m.character = *character;
    }
    for (size_t i = 0; i < motions_->size(); ++i) {
      Motion& m = (*motions_)[i];
      auto sweep = PrepareSweepClip(MotionNames()[i], m.character, &m.asset, m.asset.clips.at(0),
                                    kStride);
      ASSERT_TRUE(sweep.ok()) << sweep.message();
      ASSERT_TRUE(sweep->sourceIsSkin);
      m.sweep = *sweep;
    }
  }
  static void TearDownTestSuite() { delete motions_; }

  // Every motion onto one target: its egocentric and baseline tallies.
  static void Score(const Character& target, const Asset& asset, SweepTally* ego,
                    SweepTally* base) {
    auto surface = ContactSurface::Create(target, &asset);
    ASSERT_TRUE(surface.ok()) << surface.message();
    ASSERT_TRUE(surface->isSkin());
    for (const Motion& m : *motions_) {
      auto score = ScoreSweepTarget(m.sweep, target, &*surface);
      ASSERT_TRUE(score.ok()) << m.sweep.name << ": " << score.message();
      ego->Add(score->egocentric);
      base->Add(score->baseline);
    }
  }

  static std::vector<Motion>* motions_;
};
std::vector<Motion>* BodySweep::motions_ = nullptr;

// Measured on this subset (kept fractions, egocentric), rounded down to the percent.
const std::map<std::string, double> kClassFloor = {
    {"typical", 0.87},  {"toddler", 0.58},    {"child", 0.85},    {"tall", 0.70},
    {"thin", 0.76},     {"thickLimbed", 0.68}, {"stocky", 0.60},   {"bigBelly", 0.73},
    {"longArms", 0.91}, {"shortArms", 0.66},   {"longLegs", 0.99}, {"shortLegs", 0.62},
    {"bigHead", 0.96}};
constexpr double kOverallFloor = 0.76;

// Measured leftHand-rightHand contact-frames kept (HandsThatTouchEachOtherStayTogether).
constexpr int kHandsBellyStocky = 13, kHandsBellyThick = 15, kHandsHeadThick = 13;

TEST_F(BodySweep, GeneratedBodiesKeepTheirFloorsAndBeatTheBaseline) {
  SweepTally allEgo, allBase;
  int below = 0;
  for (const SweepBody& body : SweepBodies(1)) {
    SCOPED_TRACE(body.name);
    auto asset = GenerateCharacter(body.measurements, GeneratorOptions{body.name});
    ASSERT_TRUE(asset.ok()) << asset.message();
    auto character = BuildCharacter(*asset, {});
    ASSERT_TRUE(character.ok()) << character.message();
    SweepTally ego, base;
    Score(*character, *asset, &ego, &base);
    ASSERT_GT(ego.measured, 0);
    std::printf("%-16s kept egocentric %5.1f %%, baseline %5.1f %% of %ld (target >= 90 %%)\n",
                body.name.c_str(), 100 * ego.KeptFraction(), 100 * base.KeptFraction(),
                ego.measured);
    EXPECT_GE(ego.KeptFraction(), kClassFloor.at(body.bodyClass));
    EXPECT_GE(ego.kept, base.kept);
    below += ego.kept < base.kept ? 1 : 0;
    allEgo.Add(ego);
    allBase.Add(base);
  }
  std::printf("overall kept egocentric %.1f %%, baseline %.1f %% of %ld; bodies below the "
              "baseline %d. TARGET (not met yet): >= 95 %% overall, >= 90 %% per class, none "
              "below the baseline\n",
              100 * allEgo.KeptFraction(), 100 * allBase.KeptFraction(), allEgo.measured, below);
  EXPECT_GE(allEgo.KeptFraction(), kOverallFloor);
  EXPECT_GT(allEgo.KeptFraction(), allBase.KeptFraction());
}

// Hands that touch each other on the source (docs/choices.md "Hands that touch each other"): on
// the bodies where the hands, each mapped to its own spot of a wider belly or head, ended apart
// (0 of the leftHand-rightHand contact-frames kept without it), the two hands meet with
// `handPair` (off by default), and the clip's other contacts (the hands on the belly and head) are
// not lost for it: at least as many as without it. Counts measured on this subset (2026-12-22).
TEST_F(BodySweep, HandsThatTouchEachOtherStayTogether) {
  struct Case {
    const char* body;
    const char* motion;
    int handsKeptAtLeast;  // of the leftHand-rightHand contact-frames
  };
  // Not toddler_00: there the hands still do not meet and hands_on_belly loses 13 hand-pelvis
  // contact-frames (docs/choices.md "Hands that touch each other": what is not solved).
  const Case cases[] = {{"stocky_00", "hands_on_belly", kHandsBellyStocky},
                        {"thickLimbed_00", "hands_on_belly", kHandsBellyThick},
                        {"thickLimbed_00", "hands_on_head", kHandsHeadThick}};
  const int handsPair =
      ContactPartPairIndex(PartPair{static_cast<uint8_t>(BodyPart::kLeftHand),
                                    static_cast<uint8_t>(BodyPart::kRightHand)});
  ASSERT_GE(handsPair, 0);
  const std::vector<SweepBody> bodies = SweepBodies(1);
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.body) + " " + c.motion);
    const SweepBody* body = nullptr;
    for (const SweepBody& b : bodies)
      if (b.name == c.body) body = &b;
    ASSERT_NE(body, nullptr);
    const Motion* motion = nullptr;
    for (const Motion& m : *motions_)
      if (m.sweep.name == c.motion) motion = &m;
    ASSERT_NE(motion, nullptr);
    auto asset = GenerateCharacter(body->measurements, GeneratorOptions{body->name});
    ASSERT_TRUE(asset.ok()) << asset.message();
    auto character = BuildCharacter(*asset, {});
    ASSERT_TRUE(character.ok()) << character.message();
    auto surface = ContactSurface::Create(*character, &*asset);
    ASSERT_TRUE(surface.ok()) << surface.message();
    RetargetOptions pair;
    pair.handPair = true;
    auto with = ScoreSweepTarget(motion->sweep, *character, &*surface, {}, pair);
    auto without = ScoreSweepTarget(motion->sweep, *character, &*surface, {}, {});
    ASSERT_TRUE(with.ok() && without.ok());
    const SkinContactSummary& w = with->egocentric.skin;
    const SkinContactSummary& wo = without->egocentric.skin;
    const int others = (w.kept - w.pairs[handsPair].kept), othersWithout =
                                                                (wo.kept - wo.pairs[handsPair].kept);
    std::printf("%-15s %-15s hands together %d / %d (without the hand pair %d); the other "
                "contacts %d (without %d)\n",
                c.body, c.motion, w.pairs[handsPair].kept, w.pairs[handsPair].measured,
                wo.pairs[handsPair].kept, others, othersWithout);
    EXPECT_GE(w.pairs[handsPair].kept, c.handsKeptAtLeast);
    EXPECT_GE(others, othersWithout);
  }
}

// Real characters (../shared/data/characters): CesiumMan and RiggedFigure.
TEST_F(BodySweep, RealCharactersKeepTheirFloors) {
  if (!test::HaveSharedData()) GTEST_SKIP() << "../shared/data absent";
  struct Real {
    const char* file;
    double egocentricFloor;
    bool aboveBaseline;  // holds today
  };
  // RiggedFigure: egocentric keeps fewer contacts than the baseline today (docs/evaluation.md).
  for (const Real& r : {Real{"khronos_CesiumMan.glb", 0.61, true},
                        Real{"khronos_RiggedFigure.glb", 0.35, false}}) {
    SCOPED_TRACE(r.file);
    auto asset = LoadAsset(test::ReadBytes(test::SharedData(std::string("characters/") + r.file)),
                           {});
    ASSERT_TRUE(asset.ok()) << asset.message();
    auto character = BuildCharacter(*asset, {});
    ASSERT_TRUE(character.ok()) << character.message();
    SweepTally ego, base;
    Score(*character, *asset, &ego, &base);
    std::printf("%-26s kept egocentric %5.1f %%, baseline %5.1f %% of %ld\n", r.file,
                100 * ego.KeptFraction(), 100 * base.KeptFraction(), ego.measured);
    EXPECT_GE(ego.KeptFraction(), r.egocentricFloor);
    if (r.aboveBaseline) {
      EXPECT_GE(ego.kept, base.kept);
    }
  }
}

}  // namespace
}  // namespace egomap
