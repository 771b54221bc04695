// Contacts on the real skin (METHOD.md section 8): the body-surface metrics of
// contact_assets_test.cc measure the crude surface (capsules, trunk mesh); here each authored
// contact of our motions (the performer's hand skin within 1 cm of its body skin, checked by
// assets_test.cc) is measured on the TARGET's own skinned mesh after retargeting: the skin gap
// between the same parts, as a share of the target height, and vertices passing into the other
// part. It is the ground truth behind the crude-surface numbers, and it shows both sides of the
// choice of docs/choices.md "Surface gap" (see the assertions).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "egomap/character.h"
#include "egomap/generator.h"
#include "egomap/retargeter.h"
#include "skin_util.h"
#include "test_util.h"

namespace egomap {
namespace {

struct SkinScore {
  float meanGap = 0.0f;  // mean over the contacts of |skin gap| / target height
  float maxGap = 0.0f;
  int inside = 0;  // contacts with a vertex inside the other part
  int contacts = 0;
};

class ContactSkin : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // Generated in memory (the same bytes as assets/characters, AssetsTest checks it) so that the
    // mesh primitives keep their part names (a glTF primitive has none).
    for (const ShippedCharacter& c : ShippedCharacters()) {
      if (c.name != "performer" && c.name != "child" && c.name != "alien" && c.name != "woman")
        continue;
      auto asset = GenerateCharacter(c.measurements, GeneratorOptions{c.name});
      ASSERT_TRUE(asset.ok()) << asset.message();
      if (c.name == "performer")
        performer_ = new Asset(*asset);
      else
        targets_[c.name] = *asset;
    }
    ASSERT_NE(performer_, nullptr);
    ASSERT_EQ(targets_.size(), 3u);
    auto motions = GenerateMotions(*performer_);
    ASSERT_TRUE(motions.ok()) << motions.message();
    motions_ = new std::vector<GeneratedMotion>(*motions);
  }
  static void TearDownTestSuite() {
    delete performer_;
    delete motions_;
  }

  static SkinScore Score(const GeneratedMotion& m, const std::string& target,
                         const RetargetOptions& options) {
    const Asset& t = targets_.at(target);
    auto source = BuildCharacter(*performer_, {});
    auto character = BuildCharacter(t, {});
    EXPECT_TRUE(source.ok() && character.ok());
    auto r = Retargeter::Create(*source, *character, options);
    EXPECT_TRUE(r.ok()) << r.message();
    const test::Joined joined = test::JoinedAtRest(t);
    std::vector<Transform> sourceLocal(source->skeleton.jointCount());
    std::vector<Transform> targetLocal(character->skeleton.jointCount());
    std::vector<glm::mat4> global(character->skeleton.jointCount());
    SkinScore s;
    for (const AuthoredContact& c : m.contacts) {
      EXPECT_OK(
          SampleClip(source->skeleton, m.clip, static_cast<float>(c.frame) / 30.0f, sourceLocal));
      EXPECT_OK((*r)->Retarget(sourceLocal, targetLocal));
      EXPECT_OK(ComputeGlobalMatrices(character->skeleton, targetLocal, global));
      const test::Gap g =
          test::Measure(test::SkinAll(t, global), c.effectorParts, c.bodyParts, &joined);
      const float gap = g.distance / character->height;
      s.meanGap += gap;
      s.maxGap = std::max(s.maxGap, gap);
      s.inside += g.inside > 0 ? 1 : 0;
      ++s.contacts;
    }
    if (s.contacts > 0) s.meanGap /= s.contacts;
    return s;
  }

  static Asset* performer_;
  static std::vector<GeneratedMotion>* motions_;
  static std::map<std::string, Asset> targets_;
};
Asset* ContactSkin::performer_ = nullptr;
std::vector<GeneratedMotion>* ContactSkin::motions_ = nullptr;
std::map<std::string, Asset> ContactSkin::targets_;

// The hand motions (the ones tests/contact_assets_test.cc checks on the crude surface).
TEST_F(ContactSkin, HandsStayOnTheTargetsSkin) {
  RetargetOptions plain;
  plain.surfaceGap = false;
  RetargetOptions baseline;
  baseline.mode = RetargetMode::kBaseline;
  SkinScore total[3];
  for (const GeneratedMotion& m : *motions_) {
    if (m.name != "hand_over_mouth" && m.name != "hands_on_head" && m.name != "hands_on_belly" &&
        m.name != "hand_on_opposite_shoulder" && m.name != "arms_crossed")
      continue;
    for (const char* target : {"child", "alien", "woman"}) {
      const SkinScore e = Score(m, target, {});
      const SkinScore p = Score(m, target, plain);
      const SkinScore b = Score(m, target, baseline);
      std::printf(
          "%-26s %-6s skin gap mean/max (%% H) ego %.2f/%.2f no-surface-gap %.2f/%.2f "
          "baseline %.2f/%.2f | contacts with a vertex inside: %d %d %d of %d\n",
          m.name.c_str(), target, 100 * e.meanGap, 100 * e.maxGap, 100 * p.meanGap, 100 * p.maxGap,
          100 * b.meanGap, 100 * b.maxGap, e.inside, p.inside, b.inside, e.contacts);
      ASSERT_GT(e.contacts, 0) << m.name;
      const SkinScore* s[3] = {&e, &p, &b};
      for (int k = 0; k < 3; ++k) {
        total[k].meanGap += s[k]->meanGap;
        total[k].maxGap = std::max(total[k].maxGap, s[k]->maxGap);
        total[k].inside += s[k]->inside;
        total[k].contacts += s[k]->contacts;
      }
    }
  }
  std::printf(
      "all: mean skin gap (%% H) ego %.3f, no surface gap %.3f, baseline %.3f; contacts "
      "with a vertex inside %d, %d, %d of %d\n",
      100 * total[0].meanGap / 15, 100 * total[1].meanGap / 15, 100 * total[2].meanGap / 15,
      total[0].inside, total[1].inside, total[2].inside, total[0].contacts);
  // What the skin shows (measured, docs/choices.md "Surface gap"): fewer contacts where the
  // hand sinks into the body than without the surface gap and than the baseline (24, 34, 42 of
  // 48), but where it does not sink, the egocentric hand floats higher (mean 0.34 % H vs 0.13 and
  // 0.08, whose small gaps are mostly hands inside the body): on the child up to 2.65 % H above
  // the head and 0.84 % above the belly. The claims are the order of the sinking counts; the
  // floating gap is bounded by its measured state so that it cannot grow unnoticed.
  EXPECT_LT(total[0].inside, total[1].inside);
  EXPECT_LT(total[1].inside, total[2].inside);
  EXPECT_LT(total[0].maxGap, 0.03f);
  EXPECT_LT(total[0].meanGap / 15, 0.004f);
}

}  // namespace
}  // namespace egomap
