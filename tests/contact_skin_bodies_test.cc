// Contacts kept on the skin of bodies nobody tuned the method on (docs/choices.md "Effector
// extent"): generated bodies across the appendix Table 1 space (a thick-limbed toddler, a stocky
// adult, a big belly, long arms, short arms, a thin tall adult), the performer's authored contacts
// of every shipped motion that has them, measured on the target's own skinned mesh. A contact is
// kept when the effector's skin is within 1.5 % of the target height of the part it touched on
// the source and sinks into it by at most 1 cm more than the source does.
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

struct Body {
  const char* name;
  BodyMeasurements m;
};

BodyMeasurements Make(float h, float al, float uar, float lar, float ll, float ulr, float llr,
                      float bt, float headSize = 0.0f) {
  BodyMeasurements m;
  m.height = h;
  m.armLength = al;
  m.upperArmRadius = uar;
  m.lowerArmRadius = lar;
  m.legLength = ll;
  m.upperLegRadius = ulr;
  m.lowerLegRadius = llr;
  m.bellyThickness = bt;
  m.headSize = headSize;
  return m;
}

// None of these is a shipped character; the method was not tuned on them.
std::vector<Body> Bodies() {
  return {
      {"toddler", Make(0.9f, 0.30f, 0.045f, 0.038f, 0.34f, 0.07f, 0.05f, 0.2f, 0.2f)},
      {"stocky", Make(1.6f, 0.6f, 0.065f, 0.05f, 0.72f, 0.095f, 0.065f, 0.34f)},
      {"bigbelly", Make(1.75f, 0.58f, 0.05f, 0.04f, 0.82f, 0.085f, 0.055f, 0.42f)},
      {"longarms", Make(1.7f, 0.82f, 0.04f, 0.032f, 0.8f, 0.07f, 0.045f, 0.22f)},
      {"shortarms", Make(1.7f, 0.5f, 0.05f, 0.04f, 0.8f, 0.075f, 0.05f, 0.24f)},
      {"thintall", Make(2.0f, 0.7f, 0.035f, 0.027f, 1.0f, 0.06f, 0.04f, 0.2f)},
  };
}

// Deepest effector vertex inside a body part (or body vertex inside the effector), metres.
float Depth(const test::Posed& posed, const std::vector<std::string>& effector,
            const std::vector<std::string>& body, const test::Joined& joined) {
  float depth = 0.0f;
  auto oneWay = [&](const std::string& from, const std::string& to) {
    const std::vector<glm::vec3>& pos = posed.positions.at(to);
    const std::vector<uint32_t>& idx = posed.prims.at(to)->indices;
    for (const glm::vec3& p : posed.positions.at(from)) {
      if (!test::Inside(pos, idx, p)) continue;
      float nearest = 1e9f;
      for (size_t t = 0; t < idx.size(); t += 3)
        nearest = std::min(nearest,
                           test::PointTriangleDistance(p, pos[idx[t]], pos[idx[t + 1]], pos[idx[t + 2]]));
      depth = std::max(depth, nearest);
    }
  };
  for (const std::string& e : effector)
    for (const std::string& b : body) {
      if (e == b || joined.count({e, b}) != 0) continue;
      oneWay(e, b);
      oneWay(b, e);
    }
  return depth;
}

struct Tally {
  int kept = 0, total = 0;
};

TEST(ContactSkinBodies, ContactsKeptOnUntunedBodies) {
  auto performer = GenerateCharacter(ShippedCharacters()[0].measurements, GeneratorOptions{"performer"});
  ASSERT_OK(performer);
  ASSERT_EQ(ShippedCharacters()[0].name, "performer");
  auto source = BuildCharacter(*performer, {});
  ASSERT_OK(source);
  CharacterOptions fitOptions;
  fitOptions.fitTrunkFaces = true;
  auto fittedSource = BuildCharacter(*performer, fitOptions);
  ASSERT_OK(fittedSource);
  auto motions = GenerateMotions(*performer);
  ASSERT_OK(motions);
  const test::Joined sourceJoined = test::JoinedAtRest(*performer);
  RetargetOptions extent;
  extent.effectorExtent = true;
  RetargetOptions baseline;
  baseline.mode = RetargetMode::kBaseline;
  RetargetOptions paper;
  paper.paper = true;
  // Modes: the defaults, with the effector extent, with the faces on the skin (source and target),
  // both, the baseline, the paper's plain method.
  constexpr int kModes = 6;
  const RetargetOptions modes[kModes] = {{}, extent, {}, extent, baseline, paper};
  const bool facesOnSkin[kModes] = {false, false, true, true, false, false};
  const char* modeNames[kModes] = {"egocentric", "effector-extent", "faces",
                                   "faces+extent", "baseline", "paper"};
  Tally all[kModes];
  std::vector<glm::mat4> global(source->skeleton.jointCount());
  std::vector<Transform> in(source->skeleton.jointCount());
  // The source's own depth at each contact.
  std::map<std::pair<std::string, int>, float> sourceDepth;
  for (const GeneratedMotion& m : *motions)
    for (const AuthoredContact& c : m.contacts) {
      ASSERT_OK(SampleClip(source->skeleton, m.clip, c.frame / 30.0f, in));
      ASSERT_OK(ComputeGlobalMatrices(source->skeleton, in, global));
      sourceDepth[{m.name, c.frame}] =
          Depth(test::SkinAll(*performer, global), c.effectorParts, c.bodyParts, sourceJoined);
    }
  for (const Body& body : Bodies()) {
    auto asset = GenerateCharacter(body.m, GeneratorOptions{body.name});
    ASSERT_OK(asset);
    auto target = BuildCharacter(*asset, {});
    ASSERT_OK(target);
    auto fitted = BuildCharacter(*asset, fitOptions);
    ASSERT_OK(fitted);
    const test::Joined joined = test::JoinedAtRest(*asset);
    Tally perBody[kModes];
    for (int mode = 0; mode < kModes; ++mode) {
      auto r = facesOnSkin[mode] ? Retargeter::Create(*fittedSource, *fitted, modes[mode])
                                 : Retargeter::Create(*source, *target, modes[mode]);
      ASSERT_OK(r);
      std::vector<Transform> out(target->skeleton.jointCount());
      for (const GeneratedMotion& m : *motions) {
        for (const AuthoredContact& c : m.contacts) {
          ASSERT_OK(SampleClip(source->skeleton, m.clip, c.frame / 30.0f, in));
          ASSERT_OK((*r)->Retarget(in, out));
          global.resize(target->skeleton.jointCount());
          ASSERT_OK(ComputeGlobalMatrices(target->skeleton, out, global));
          const test::Posed posed = test::SkinAll(*asset, global);
          const test::Gap g = test::Measure(posed, c.effectorParts, c.bodyParts, &joined);
          const float depth = Depth(posed, c.effectorParts, c.bodyParts, joined);
          const float own = sourceDepth.at({m.name, c.frame});
          const bool kept = g.distance <= 0.015f * target->height && depth <= own + 0.01f;
          perBody[mode].kept += kept;
          ++perBody[mode].total;
          if (mode == 0 && !kept)
            std::printf("  lost %-9s %-26s frame %3d gap %.2f %% H depth %.1f cm (source %.1f)\n",
                        body.name, m.name.c_str(), c.frame, 100 * g.distance / target->height,
                        100 * depth, 100 * own);
        }
      }
    }
    std::printf("%-9s kept:", body.name);
    for (int mode = 0; mode < kModes; ++mode) {
      std::printf(" %s %d/%d", modeNames[mode], perBody[mode].kept, perBody[mode].total);
      all[mode].kept += perBody[mode].kept;
      all[mode].total += perBody[mode].total;
    }
    std::printf("\n");
    // Never below the baseline on a body.
    EXPECT_GE(perBody[0].kept, perBody[4].kept) << body.name;
  }
  std::printf("all kept:");
  for (int mode = 0; mode < kModes; ++mode)
    std::printf(" %s %d/%d (%.0f %%)", modeNames[mode], all[mode].kept, all[mode].total,
                100.0 * all[mode].kept / all[mode].total);
  std::printf("\n");
  // Measured (docs/choices.md "Effector extent"): the defaults keep more contacts than the
  // paper's plain method and than the baseline.
  EXPECT_GT(all[0].kept, all[5].kept);
  EXPECT_GT(all[0].kept, all[4].kept);
}

}  // namespace
}  // namespace egomap
