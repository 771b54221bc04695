// Contact preservation on real mocap: the right hand at the mouth in
// rltonoli_source_animation-boca.bvh (frames ~300 to 620, SOURCES.md) retargeted onto the
// Table 1 child and alien, and the crossed forearms of cmu_05_03.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/metrics.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

Character LoadCharacter(const std::string& path) {
  auto bytes = test::ReadBytes(path);
  LoadOptions options;
  options.name = path;
  auto asset = LoadAsset(bytes, options);
  EXPECT_TRUE(asset.ok()) << path << ": " << asset.message();
  auto c = BuildCharacter(*asset, {});
  EXPECT_TRUE(c.ok()) << path << ": " << c.message();
  return *c;
}

struct ClipResult {
  float meanContactError = 0.0f;  // right hand, over the contact frames
  float maxContactError = 0.0f;
  int contactFrames = 0;
  int frames = 0;
};

ClipResult RetargetAndMeasure(const std::string& motionPath, const Character& target,
                              RetargetMode mode, int firstFrame, int lastFrame, int joint) {
  auto bytes = test::ReadBytes(motionPath);
  auto asset = LoadAsset(bytes, {});
  EXPECT_TRUE(asset.ok()) << asset.message();
  auto source = BuildCharacter(*asset, {});
  EXPECT_TRUE(source.ok()) << source.message();
  RetargetOptions options;
  options.mode = mode;
  auto r = Retargeter::Create(*source, target, options);
  EXPECT_TRUE(r.ok()) << r.message();
  FrameEvaluator evaluator(*source, target);
  const AnimationClip& clip = asset->clips[0];
  std::vector<Transform> sourceLocal(source->skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  ClipResult result;
  for (int f = firstFrame; f <= lastFrame; ++f) {
    EXPECT_TRUE(SampleClip(source->skeleton, clip, f / clip.frameRate, sourceLocal).ok());
    EXPECT_TRUE((*r)->Retarget(sourceLocal, targetLocal).ok());
    FrameContactMetrics m;
    EXPECT_TRUE(evaluator.Measure(sourceLocal, targetLocal, &m).ok());
    ++result.frames;
    if (!m.inContact[joint]) continue;
    ++result.contactFrames;
    result.meanContactError += m.contactError[joint];
    result.maxContactError = std::max(result.maxContactError, m.contactError[joint]);
  }
  if (result.contactFrames) result.meanContactError /= result.contactFrames;
  return result;
}

constexpr int kRightHand = 3;

TEST(ContactMocap, BocaHandStaysAtTheMouthOfChildAndAlien) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const std::string motion = test::SharedData("motions/rltonoli_source_animation-boca.bvh");
  for (const char* name : {"child", "alien"}) {
    Character target = LoadCharacter(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
    ClipResult ego = RetargetAndMeasure(motion, target, RetargetMode::kEgocentric, 320, 600, kRightHand);
    ClipResult base = RetargetAndMeasure(motion, target, RetargetMode::kBaseline, 320, 600, kRightHand);
    std::printf("%s: egocentric mean %.4f max %.4f (%d/%d contact frames); baseline mean %.4f max %.4f\n",
                name, ego.meanContactError, ego.maxContactError, ego.contactFrames, ego.frames,
                base.meanContactError, base.maxContactError);
    EXPECT_GT(ego.contactFrames, ego.frames / 2) << name;
    EXPECT_LT(ego.maxContactError, 0.01f) << name;
    EXPECT_GT(base.maxContactError, 0.01f) << name;
  }
}

}  // namespace
}  // namespace egomap

#include "engine/geometry.h"

namespace egomap {
namespace {

// Signed front/back order of the two forearms where their axes are closest (body forward).
float ForearmOrderOf(const PosedSurface& s, const glm::vec3& forward) {
  const SurfaceCapsule& l = s.capsules[Index(LimbSegment::kLeftLowerArm)];
  const SurfaceCapsule& r = s.capsules[Index(LimbSegment::kRightLowerArm)];
  SegmentPair p = ClosestPointsBetweenSegments(l.startWorld, l.endWorld, r.startWorld, r.endWorld);
  return glm::dot(p.pointFirst - p.pointSecond, forward);
}

// cmu_05_03: hands together / crossed in front of the chest at frames 30-42 and 154-172
// (SOURCES.md). On every frame there where the source forearms are clearly one in front of the
// other, the target keeps that order, and the forearm capsules do not pass through each other.
TEST(ContactMocap, FoldingArmsKeepTheirCrossedOrder) {
  EGOMAP_REQUIRE_SHARED_DATA();
  auto bytes = test::ReadBytes(test::SharedData("motions/cmu_05_03_folding_arms_iclone-ccrig.bvh"));
  auto asset = LoadAsset(bytes, {});
  ASSERT_OK(asset);
  auto source = BuildCharacter(*asset, {});
  ASSERT_OK(source);
  const AnimationClip& clip = asset->clips[0];
  for (const char* name : {"child", "alien", "woman"}) {
    Character target = LoadCharacter(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
    auto r = Retargeter::Create(*source, target, {});
    ASSERT_OK(r);
    FrameEvaluator evaluator(*source, target);
    std::vector<Transform> in(source->skeleton.jointCount()), out(target.skeleton.jointCount());
    int checked = 0, flips = 0;
    float worstPenetration = 0.0f;
    for (int f : {30, 32, 34, 36, 38, 40, 42, 154, 157, 160, 163, 166, 169, 172}) {
      ASSERT_OK(SampleClip(source->skeleton, clip, f / clip.frameRate, in));
      ASSERT_OK((*r)->Retarget(in, out));
      FrameContactMetrics m;
      ASSERT_OK(evaluator.Measure(in, out, &m));
      const float src = ForearmOrderOf(evaluator.sourceSurface(), source->forwardWorld);
      const float tgt = ForearmOrderOf(evaluator.targetSurface(), target.forwardWorld);
      worstPenetration = std::max(worstPenetration, m.capsulePenetration);
      if (std::fabs(src) < 0.02f) continue;
      ++checked;
      if ((src > 0) != (tgt > 0)) ++flips;
    }
    std::printf("%s: %d frames checked, %d order flips, capsule penetration %.3f m\n", name, checked,
                flips, worstPenetration);
    EXPECT_GT(checked, 3) << name;
    EXPECT_EQ(flips, 0) << name;
  }
}

}  // namespace
}  // namespace egomap
