// Feet on the floor and legs that follow the source (docs/choices.md "Floor and foot planting",
// "Legs away from contact"; docs/evaluation.md "Feet and legs"): the planting's temporal state
// (Reset, RetargetClip = frame by frame), the Wizard and Robot legs on a standing motion, and the
// planted feet of real mocap against the baseline.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/foot_metrics.h"
#include "egomap/io.h"
#include "egomap/metrics.h"
#include "egomap/retargeter.h"
#include "engine/base_retarget.h"
#include "engine/foot_planting.h"
#include "test_util.h"

namespace egomap {
namespace {

using test::LoadFile;

Character Build(const Asset& asset) {
  auto c = BuildCharacter(asset, {});
  EXPECT_TRUE(c.ok()) << c.message();
  return c.ok() ? *c : Character();
}

// Frame by frame, both modes, through the eval's FootMetricsAccumulator (on the target's skin).
struct FeetResult {
  FootMetrics egocentric, baseline;
};
FeetResult MeasureFeet(const Character& source, const AnimationClip& clip, const Character& target,
                       const Asset& targetAsset, RetargetOptions options = {}, int maxFrames = 100000) {
  const int frames = std::min(clip.frameCount(), maxFrames);
  std::vector<std::vector<Transform>> out[2];
  for (int m = 0; m < 2; ++m) {
    options.mode = m == 0 ? RetargetMode::kEgocentric : RetargetMode::kBaseline;
    auto r = Retargeter::Create(source, target, options);
    EXPECT_TRUE(r.ok()) << r.message();
    std::vector<Transform> sourceLocal(source.skeleton.jointCount());
    std::vector<Transform> targetLocal(target.skeleton.jointCount());
    for (int f = 0; f < frames; ++f) {
      EXPECT_OK(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
      EXPECT_OK((*r)->Retarget(sourceLocal, targetLocal, 1.0f / clip.frameRate));
      out[m].push_back(targetLocal);
    }
  }
  FeetResult result;
  for (int m = 0; m < 2; ++m) {
    FrameEvaluator evaluator(source, target);
    FootMetricsAccumulator feet(source, target, &targetAsset, clip.frameRate);
    std::vector<Transform> sourceLocal(source.skeleton.jointCount());
    std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
    std::vector<glm::mat4> baselineGlobal(target.skeleton.jointCount());
    for (int f = 0; f < frames; ++f) {
      EXPECT_OK(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
      FrameContactMetrics contacts;
      EXPECT_OK(evaluator.Measure(sourceLocal, out[m][f], &contacts));
      EXPECT_OK(ComputeGlobalMatrices(source.skeleton, sourceLocal, sourceGlobal));
      EXPECT_OK(ComputeGlobalMatrices(target.skeleton, out[1][f], baselineGlobal));
      feet.AddFrame(sourceGlobal, evaluator.targetGlobal(), baselineGlobal, contacts);
    }
    (m == 0 ? result.egocentric : result.baseline) = feet.Summary();
  }
  return result;
}

void Print(const char* what, const FootMetrics& f) {
  std::printf("%-40s planted %5d height %.3f%% (max %.3f%%) depth %.2f cm slide %.4f H/s "
              "(source %.4f) leg drift %.2f deg (max %.1f) on %d frames%s\n",
              what, f.plantedSamples, 100 * f.meanPlantedHeight, 100 * f.maxPlantedHeight,
              100 * f.maxDepthBelowFloor, f.slidePerSecond, f.sourceSlidePerSecond,
              f.legDriftMeanDegrees, f.legDriftMaxDegrees, f.legFreeFrames, f.onSkin ? " (skin)" : "");
}

// The clip as `egomap eval --max-frames 240` samples it: every n-th frame, n = ceil(frames / 240).
AnimationClip SampledAsEval(AnimationClip clip) {
  clip.frameRate /= static_cast<float>((clip.frameCount() + 239) / 240);
  return clip;
}

// The clip onto the character file at `path`, both methods, printed.
FeetResult MeasureFeetOnto(const Character& source, const AnimationClip& clip,
                           const std::string& path) {
  const Asset a = LoadFile(path);
  const FeetResult r = MeasureFeet(source, clip, Build(a), a);
  const std::string name = path.substr(path.rfind('/') + 1);
  Print((name + " egocentric").c_str(), r.egocentric);
  Print((name + " baseline").c_str(), r.baseline);
  return r;
}

// The heel and toe points lie on the floor at rest, under the ankle and the toes.
TEST(FootPlanting, ContactPointsAreOnTheFloorAtRest) {
  const Asset a = LoadFile(test::SourcePath("assets/characters/woman.glb"));
  const Character c = Build(a);
  const FootContactPoints points = ComputeFootContactPoints(c);
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < 2; ++k) {
      const glm::vec3 p = ContactPointWorld(points.points[side][k], c.restGlobal);
      EXPECT_NEAR(p.y, c.floorY, 1e-5f) << side << " " << k;
    }
  const glm::vec3 heel = ContactPointWorld(points.points[0][0], c.restGlobal);
  const glm::vec3 ankle = PositionOf(c.restGlobal[c.resolvedJoint[Index(HumanBone::kLeftFoot)]]);
  EXPECT_NEAR(heel.x, ankle.x, 1e-5f);
  EXPECT_NEAR(heel.z, ankle.z, 1e-5f);
}

// The planting is the only temporal state: RetargetClip (which resets first) equals Reset() and
// Retarget() frame by frame at 1 / rate, and a second pass after Reset() gives the same frames.
TEST(FootPlanting, RetargetClipEqualsFrameByFrameAndResetRestarts) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  const Character target = Build(LoadFile(test::SourcePath("assets/characters/child.glb")));
  AnimationClip clip = m.clips[0];
  auto r = Retargeter::Create(source, target);
  ASSERT_TRUE(r.ok()) << r.message();
  // The first 200 frames of the jumps (a shorter clip keeps the test quick).
  for (Track& t : clip.tracks) {
    const size_t n = std::min<size_t>(t.times.size(), 200);
    t.times.resize(n);
    t.values.resize(n);
  }
  clip.duration = 199.0f / clip.frameRate;
  auto whole = (*r)->RetargetClip(clip);
  ASSERT_TRUE(whole.ok()) << whole.message();
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  int plantedFrames = 0;
  for (int pass = 0; pass < 2; ++pass) {
    (*r)->Reset();
    float worst = 0.0f;
    for (int f = 0; f < clip.frameCount(); ++f) {
      ASSERT_OK(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
      ASSERT_OK((*r)->Retarget(sourceLocal, targetLocal, 1.0f / clip.frameRate));
      if (pass == 0) plantedFrames += (*r)->FootPlanted(0) || (*r)->FootPlanted(1);
      for (int j = 0; j < target.skeleton.jointCount(); ++j) {
        const glm::vec4 q = whole->tracks[j].values[f];
        const glm::quat& got = targetLocal[j].rotation;
        worst = std::max(worst, glm::length(glm::vec4(got.x, got.y, got.z, got.w) - q));
      }
    }
    EXPECT_EQ(worst, 0.0f) << "pass " << pass;
  }
  EXPECT_GT(plantedFrames, 20);  // the clip does plant its feet
  EXPECT_FALSE((*r)->Retarget(sourceLocal, targetLocal, 0.0f).ok());  // a bad time step is an error
}

// quaternius Wizard and Robot on rltonoli boca (standing, no leg contact): their leg capsules
// (0.21 m thighs in the Wizard's robe, 0.19 m shins on the Robot) are far thicker than the space
// between the legs, and the other leg's capsule candidates, holding half of the knee's weight,
// put the knee half a metre out: 40-55 degrees of leg drift. With the legs following the base
// retarget away from contact, under 5 degrees (measured 0.4-1.2).
TEST(FootPlanting, WizardAndRobotLegsFollowTheSourceOnBoca) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/rltonoli_source_animation-boca.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  for (const char* name : {"quaternius_Wizard", "quaternius_Robot"}) {
    const Asset a = LoadFile(test::SharedData(std::string("characters/") + name + ".glb"));
    const Character target = Build(a);
    const FeetResult on = MeasureFeet(source, m.clips[0], target, a, {}, 300);
    RetargetOptions old;
    old.legsFollowSource = false;
    const FeetResult off = MeasureFeet(source, m.clips[0], target, a, old, 300);
    Print((std::string(name) + " legs follow").c_str(), on.egocentric);
    Print((std::string(name) + " without").c_str(), off.egocentric);
    EXPECT_GT(on.egocentric.legFreeFrames, 250) << name;
    EXPECT_LT(on.egocentric.legDriftMeanDegrees, 5.0f) << name;
    EXPECT_GT(off.egocentric.legDriftMeanDegrees, 20.0f) << name << " (the drift the gate removes)";
  }
}

// rltonoli boca and entender (standing, no leg contact): the legs follow the base retarget, and
// the floor takes the base's feet, which sink up to 1.9 cm into the shipped characters' floors,
// onto it. Moving the feet by the knees alone bent the standing legs by 6.2-7.8 degrees of mean
// drift from the baseline; the hips now follow the carrying feet's floor (the smaller of the two
// feet's moves), so the legs keep the transferred pose: measured 1.7-2.0 (boca), 1.0-1.2
// (entender) degrees.
TEST(FootPlanting, StandingLegsStayWithinFiveDegreesOfTheBaseline) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* motion : {"rltonoli_source_animation-boca", "rltonoli_source_animation-entender"}) {
    const Asset m = LoadFile(test::SharedData(std::string("motions/") + motion + ".bvh"));
    ASSERT_FALSE(m.clips.empty());
    const Character source = Build(m);
    const AnimationClip clip = SampledAsEval(m.clips[0]);
    for (const char* name : {"performer", "child", "alien"}) {
      const Asset a = LoadFile(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
      const Character target = Build(a);
      const FeetResult r = MeasureFeet(source, clip, target, a);
      Print((std::string(motion) + " onto " + name).c_str(), r.egocentric);
      EXPECT_GT(r.egocentric.legFreeFrames, 200) << motion << " " << name;
      EXPECT_LT(r.egocentric.legDriftMeanDegrees, 5.0f) << motion << " " << name;
      EXPECT_LT(r.egocentric.meanPlantedHeight, r.baseline.meanPlantedHeight) << motion << " " << name;
      EXPECT_LE(r.egocentric.maxDepthBelowFloor, r.baseline.maxDepthBelowFloor) << motion << " " << name;
    }
  }
}

// Mean contact error (the eval's contErr: over source joint-frames in contact, in heights) of the
// egocentric mode on a clip, frame by frame.
float MeanContactError(const Character& source, const AnimationClip& clip, const Character& target,
                       const RetargetOptions& options) {
  auto r = Retargeter::Create(source, target, options);
  EXPECT_TRUE(r.ok()) << r.message();
  FrameEvaluator evaluator(source, target);
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  double sum = 0.0;
  int samples = 0;
  for (int f = 0; f < clip.frameCount(); ++f) {
    EXPECT_OK(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
    EXPECT_OK((*r)->Retarget(sourceLocal, targetLocal, 1.0f / clip.frameRate));
    FrameContactMetrics contacts;
    EXPECT_OK(evaluator.Measure(sourceLocal, targetLocal, &contacts));
    for (int j = 0; j < kEgocentricJointCount; ++j)
      if (contacts.inContact[j]) {
        sum += contacts.contactError[j];
        ++samples;
      }
  }
  return samples > 0 ? static_cast<float>(sum / samples) : 0.0f;
}

// foot_touching_knee: the leg gate must not take the legs from the egocentric solution while the
// foot rises to the other knee (a source gap of 3-9 % of the height, which the contact metric
// counts as contact). With the knee's band alone the child's contact error was 0.69 % of the
// height against 0.40 % without the gate; with the reach band (leg_contact.h) for the reaching
// foot's leg and the reached leg, within 0.1 % of it (measured 0.40 / 0.33 child, 0.50 / 0.47
// alien, 0.21 / 0.21 woman, 0.46 / 0.44 bighead).
TEST(FootPlanting, LegGateKeepsTheFootOnTheKnee) {
  const Asset m = LoadFile(test::SourcePath("assets/motions/foot_touching_knee.glb"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  for (const char* name : {"child", "alien", "woman", "bighead"}) {
    const Character target = Build(LoadFile(test::SourcePath(std::string("assets/characters/") + name + ".glb")));
    RetargetOptions without;
    without.legsFollowSource = false;
    const float gated = MeanContactError(source, m.clips[0], target, {});
    const float ungated = MeanContactError(source, m.clips[0], target, without);
    std::printf("foot_touching_knee onto %-8s contact error %.3f %% (without the leg gate %.3f %%)\n", name,
                100 * gated, 100 * ungated);
    EXPECT_LT(gated, ungated + 0.001f) << name;
  }
}

// Real mocap (CMU 01_01: jumps, turns, steps) onto the shipped characters, on their skin: planted
// feet a third as far off the floor as the baseline's (measured 0.94-1.07 % of the height against
// 3.2-4.0 %), never more than 0.5 cm below it, and sliding no more than the source's own feet
// (scaled), less than the baseline's. The holding keeps the source's creep by design (source =
// target must give the motion back), so the slide is at most the source's (0.039 heights/s on
// this clip): the least of its step and the base retarget's.
TEST(FootPlanting, PlantedFeetStayOnTheFloorOnCmu0101) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  for (const char* name : {"child", "woman", "alien"}) {
    const Asset a = LoadFile(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
    const Character target = Build(a);
    const FeetResult r = MeasureFeet(source, m.clips[0], target, a, {}, 900);
    Print((std::string("cmu 01_01 onto ") + name + " egocentric").c_str(), r.egocentric);
    Print((std::string("cmu 01_01 onto ") + name + " baseline").c_str(), r.baseline);
    EXPECT_TRUE(r.egocentric.onSkin) << name;
    EXPECT_GT(r.egocentric.plantedSamples, 300) << name;
    EXPECT_LT(r.egocentric.meanPlantedHeight, 0.4f * r.baseline.meanPlantedHeight) << name;
    EXPECT_LT(r.egocentric.maxDepthBelowFloor, 0.005f) << name;
    EXPECT_LT(r.egocentric.slidePerSecond, r.baseline.slidePerSecond) << name;
    EXPECT_LT(r.egocentric.slidePerSecond, 1.25f * r.egocentric.sourceSlidePerSecond) << name;
  }
}

// CMU 01_01 as `egomap eval --max-frames 240` samples it (one frame in 12, the whole clip): no
// foot goes under the floor, on the skin, by more than the baseline's or 0.5 cm. The heel and toe
// points are on the floor only near the rest orientation; the sole (the foot effector's support
// points, the toes joint carrying those beyond it) is what stands on it. Before the sole was held,
// 4.5 cm onto the performer (a toe-down foot's tip), 11.5 onto CesiumMan and RiggedFigure (their
// feet rolled under the heel and toe points); measured now 0.17, 0.00, 0.00 cm.
TEST(FootPlanting, FeetStayAboveTheFloorOnCmu0101AsTheEvalSamplesIt) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  AnimationClip clip = m.clips[0];
  clip.frameRate /= 12.0f;
  for (const std::string& path : {test::SourcePath("assets/characters/performer.glb"),
                                 test::SharedData("characters/khronos_CesiumMan.glb"),
                                 test::SharedData("characters/khronos_RiggedFigure.glb")}) {
    const FeetResult r = MeasureFeetOnto(source, clip, path);
    EXPECT_TRUE(r.egocentric.onSkin) << path;
    EXPECT_GT(r.egocentric.plantedSamples, 100) << path;
    EXPECT_LT(r.egocentric.maxDepthBelowFloor, 0.005f) << path;
    EXPECT_LE(r.egocentric.maxDepthBelowFloor, r.baseline.maxDepthBelowFloor) << path;
    EXPECT_LT(r.egocentric.meanPlantedHeight, r.baseline.meanPlantedHeight) << path;
  }
}

// CMU 05_03 (folding arms, standing) as `egomap eval --max-frames 240` samples it: the knees come
// within 1.1 % of the height of each other, so the leg gate blends the egocentric legs in and out
// while the feet are planted. The hold used to be measured on the base retarget's point and let
// the gate's fade through (the egocentric foot lies up to ~16 cm from the base's): the planted
// feet slid twice the baseline's (0.093 against 0.045 H/s onto the performer). Held on the solved
// point, and let go only where a foot or hand touches that leg, they slide less than the
// baseline's (measured 0.041 / 0.045, 0.035 / 0.040 onto the child, 0.034 / 0.051 onto CesiumMan).
TEST(FootPlanting, PlantedFeetSlideNoMoreThanTheBaselineOnCmu0503) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_05_03_folding_arms_iclone-ccrig.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  const AnimationClip clip = SampledAsEval(m.clips[0]);
  for (const std::string& path : {test::SourcePath("assets/characters/performer.glb"),
                                 test::SourcePath("assets/characters/child.glb"),
                                 test::SharedData("characters/khronos_CesiumMan.glb")}) {
    const FeetResult r = MeasureFeetOnto(source, clip, path);
    EXPECT_GT(r.egocentric.plantedSamples, 100) << path;
    EXPECT_LE(r.egocentric.slidePerSecond, r.baseline.slidePerSecond) << path;
    EXPECT_LT(r.egocentric.meanPlantedHeight, r.baseline.meanPlantedHeight) << path;
  }
}

// CMU 01_01 (jumps, turns) onto the real rigs whose planted feet slid more than the baseline's
// (as `egomap eval --max-frames 240` samples it; measured then, egocentric / baseline H/s:
// CesiumMan 0.0179 / 0.0176, RiggedFigure 0.0356 / 0.0219, valid_White_F 0.0232 / 0.0213,
// valid_White_M 0.0328 / 0.0284). Three causes: a toe held while its heel lifts was turned about
// the heel (8 cm off its hold onto RiggedFigure), a heel coming down beside a held toe was held
// where the unheld pose put it, and the hold carried the source's creep, which the base
// retarget's feet do less of on these rigs. Measured now 0.0130, 0.0144, 0.0165, 0.0125.
TEST(FootPlanting, PlantedFeetSlideLessThanTheBaselineOnCmu0101OntoRealRigs) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character source = Build(m);
  const AnimationClip clip = SampledAsEval(m.clips[0]);
  for (const char* name : {"khronos_CesiumMan", "khronos_RiggedFigure", "valid_White_F_2_Busi",
                           "valid_White_M_2_Medi"}) {
    const std::string path = test::SharedData(std::string("characters/") + name + ".glb");
#if defined(EGOMAP_NO_MESHOPT) || defined(__EMSCRIPTEN__)
    // A build without meshoptimizer cannot read the VALID avatars (gltf_io_test checks its error).
    const Expected<Asset> asset = LoadAsset(test::ReadBytes(path));
    if (!asset.ok() && asset.message().find("EXT_meshopt_compression") != std::string::npos) continue;
#endif
    const FeetResult r = MeasureFeetOnto(source, clip, path);
    EXPECT_GT(r.egocentric.plantedSamples, 100) << name;
    EXPECT_LT(r.egocentric.slidePerSecond, r.baseline.slidePerSecond) << name;
    EXPECT_LT(r.egocentric.maxDepthBelowFloor, 0.005f) << name;
    EXPECT_LT(r.egocentric.meanPlantedHeight, r.baseline.meanPlantedHeight) << name;
  }
}

// A skeleton-only source's sole is a guess under a guessed floor: onto a skinned target its depth
// is not carried (above), onto itself it is, so the clip comes back. CMU 01_01's estimated sole
// goes centimetres under its floor (a toe-down foot), which the floor must then leave alone.
TEST(FootPlanting, SkeletonOnlySourceOntoItselfKeepsItsSoleDepth) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const Asset m = LoadFile(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  ASSERT_FALSE(m.clips.empty());
  const Character c = Build(m);
  ASSERT_FALSE(c.floorFromSkin);
  AnimationClip clip = m.clips[0];
  clip.frameRate /= 12.0f;
  const FootContactPoints points = ComputeFootContactPoints(c);
  auto r = Retargeter::Create(c, c);
  ASSERT_TRUE(r.ok()) << r.message();
  std::vector<Transform> local(c.skeleton.jointCount()), out(c.skeleton.jointCount());
  std::vector<glm::mat4> sourceGlobal(local.size()), targetGlobal(local.size());
  float deepest = 0.0f, worst = 0.0f;
  for (int f = 0; f < clip.frameCount(); ++f) {
    ASSERT_OK(SampleClip(c.skeleton, clip, f / clip.frameRate, local));
    ASSERT_OK((*r)->Retarget(local, out, 1.0f / clip.frameRate));
    ASSERT_OK(ComputeGlobalMatrices(c.skeleton, local, sourceGlobal));
    ASSERT_OK(ComputeGlobalMatrices(c.skeleton, out, targetGlobal));
    for (int side = 0; side < 2; ++side)
      deepest = std::max(deepest, c.floorY - LowestSoleHeight(points, side, sourceGlobal, c.upWorld));
    for (size_t j = 0; j < local.size(); ++j)
      worst = std::max(worst, glm::length(PositionOf(sourceGlobal[j]) - PositionOf(targetGlobal[j])));
  }
  std::printf("cmu 01_01 onto itself: sole down to %.2f cm under the floor, worst joint %.2e m\n",
              100 * deepest, worst);
  EXPECT_GT(deepest, 0.02f);  // the depth the floor must carry
  EXPECT_LT(worst, 1e-5f);
}

// A generated pose of `c`: each humanoid bone turned in world by `turnWorld` from its rest, every
// other joint with its nearest humanoid ancestor, the hips then moved vertically so that the
// lower knee's lowest point (LowestKneeHeight) is `kneeHeight` above the floor.
std::vector<Transform> PoseFromTurns(const Character& c, const std::array<glm::quat, kHumanBoneCount>& turnWorld,
                                     float kneeHeight) {
  const int n = c.skeleton.jointCount();
  std::vector<int> boneOf(n, -1);
  for (int b = 0; b < kHumanBoneCount; ++b)
    if (c.humanoid[static_cast<HumanBone>(b)] >= 0) boneOf[c.humanoid[static_cast<HumanBone>(b)]] = b;
  std::vector<glm::quat> turn(n, glm::quat(1, 0, 0, 0)), world(n);
  std::vector<Transform> local = c.restLocal;
  for (int j = 0; j < n; ++j) {
    const int parent = c.skeleton.parents[j];
    EXPECT_LT(parent, j) << "joints in parent order";
    turn[j] = boneOf[j] >= 0 ? turnWorld[boneOf[j]] : parent >= 0 ? turn[parent] : glm::quat(1, 0, 0, 0);
    world[j] = glm::normalize(turn[j] * RotationOf(c.restGlobal[j]));
    const glm::quat parentWorld = parent >= 0 ? world[parent] : glm::quat(1, 0, 0, 0);
    local[j].rotation = glm::normalize(glm::inverse(parentWorld) * world[j]);
  }
  std::vector<glm::mat4> global(n);
  EXPECT_OK(ComputeGlobalMatrices(c.skeleton, local, global));
  const float knee = std::min(LowestKneeHeight(c, 0, global), LowestKneeHeight(c, 1, global)) - c.floorY;
  const int hips = c.resolvedJoint[Index(HumanBone::kHips)];
  const int parent = c.skeleton.parents[hips];
  const glm::vec3 move = (kneeHeight - knee) * c.upWorld;
  local[hips].translation +=
      parent < 0 ? move : glm::vec3(glm::inverse(global[parent]) * glm::vec4(move, 0.0f));
  return local;
}

glm::vec3 RestDirection(const Character& c, HumanBone from, HumanBone to) {
  return glm::normalize(PositionOf(c.restGlobal[c.resolvedJoint[Index(to)]]) -
                        PositionOf(c.restGlobal[c.resolvedJoint[Index(from)]]));
}

// On all fours: the torso pitched forward by `torsoPitch`, the thighs straight down, the shanks
// back along the floor, the feet pointed (soles up), the arms reaching down and forward at
// `armAngle` from straight down with the elbows bent 30 degrees; the knees `kneeHeight` up.
std::vector<Transform> AllFoursPose(const Character& c, float torsoPitch, float armAngle, float kneeHeight) {
  const glm::vec3 up = c.upWorld, forward = c.forwardWorld;
  const glm::vec3 pitchAxis = glm::normalize(glm::cross(up, forward));  // turns up toward forward
  std::array<glm::quat, kHumanBoneCount> turn;
  turn.fill(glm::angleAxis(torsoPitch, pitchAxis));
  const glm::quat shankTurn = glm::angleAxis(1.5707963f, pitchAxis);  // down -> back
  const glm::quat footTurn = glm::angleAxis(3.1415927f, pitchAxis);   // toes back, sole up
  for (int side = 0; side < 2; ++side) {
    const Limb leg = side == 0 ? Limb::kLeftLeg : Limb::kRightLeg;
    const Limb arm = side == 0 ? Limb::kLeftArm : Limb::kRightArm;
    turn[Index(LimbRootBone(leg))] = RotationBetween(RestDirection(c, LimbRootBone(leg), LimbMidBone(leg)), -up);
    turn[Index(LimbMidBone(leg))] = shankTurn * RotationBetween(RestDirection(c, LimbMidBone(leg), LimbEndBone(leg)), -up);
    turn[Index(LimbEndBone(leg))] = footTurn;
    turn[Index(side == 0 ? HumanBone::kLeftToes : HumanBone::kRightToes)] = footTurn;
    const glm::vec3 upperDirection = glm::angleAxis(armAngle, pitchAxis) * -up;
    const glm::vec3 lowerDirection = glm::angleAxis(armAngle + 0.5235988f, pitchAxis) * -up;
    turn[Index(LimbRootBone(arm))] = RotationBetween(RestDirection(c, LimbRootBone(arm), LimbMidBone(arm)), upperDirection);
    const glm::quat lower = RotationBetween(RestDirection(c, LimbMidBone(arm), LimbEndBone(arm)), lowerDirection);
    turn[Index(LimbMidBone(arm))] = lower;
    turn[Index(LimbEndBone(arm))] = lower;
  }
  return PoseFromTurns(c, turn, kneeHeight);
}

// The arm angle at which the lower hand's lowest point is `handHeight` above the floor (bisection:
// the hand rises as the arms reach forward).
float ArmAngleForHandHeight(const Character& c, float torsoPitch, float kneeHeight, float handHeight) {
  float lo = 0.0f, hi = 1.4f;
  std::vector<glm::mat4> global(c.skeleton.jointCount());
  for (int i = 0; i < 40; ++i) {
    const float mid = 0.5f * (lo + hi);
    EXPECT_OK(ComputeGlobalMatrices(c.skeleton, AllFoursPose(c, torsoPitch, mid, kneeHeight), global));
    const float hand = std::min(LowestHandHeight(c, 0, global), LowestHandHeight(c, 1, global)) - c.floorY;
    (hand < handHeight ? lo : hi) = mid;
  }
  return 0.5f * (lo + hi);
}

struct FloorHeights {
  std::array<float, 2> knee, hand;  // lowest point above the character's floor, metres
  std::array<float, 2> armExtension;  // shoulder-hand distance over the arm's length
};
FloorHeights HeightsAboveFloor(const Character& c, Span<const Transform> local) {
  std::vector<glm::mat4> global(c.skeleton.jointCount());
  EXPECT_OK(ComputeGlobalMatrices(c.skeleton, local, global));
  FloorHeights h;
  for (int side = 0; side < 2; ++side) {
    h.knee[side] = LowestKneeHeight(c, side, global) - c.floorY;
    h.hand[side] = LowestHandHeight(c, side, global) - c.floorY;
    const Limb arm = side == 0 ? Limb::kLeftArm : Limb::kRightArm;
    const glm::vec3 a = PositionOf(global[c.resolvedJoint[Index(LimbRootBone(arm))]]);
    const glm::vec3 b = PositionOf(global[c.resolvedJoint[Index(LimbMidBone(arm))]]);
    const glm::vec3 e = PositionOf(global[c.resolvedJoint[Index(LimbEndBone(arm))]]);
    h.armExtension[side] = glm::length(e - a) / (glm::length(b - a) + glm::length(e - b));
  }
  return h;
}

// The floor as an element for knees and hands (docs/choices.md "Knees and hands on the floor"):
// the shipped performer on all fours, knees on the floor and hands `handHeight` up, onto bodies
// of other proportions (generated poses: no shipped or ../shared motion has a knee or a hand
// within 14 % of the height of the floor). A knee on the source floor is on the target floor and
// a hand h up is h x the hips-height ratio up, within 0.5 cm, never more than 0.5 cm under the
// floor; the baseline (the rotation transfer with the root scaled) misses by centimetres. The
// hand is moved by its arm alone: where the solved arm is already straight (the alien, woman and
// bighead: 99.3-99.6 % of its length) it stays above its goal, at the arm's full reach (measured
// 1.1, 2.6, 6.0 cm above the floor against the baseline's 4.3, 3.8, 7.5).
TEST(FootPlanting, KneesAndHandsOnTheFloorMapOntoTheTargetFloor) {
  const Asset sourceAsset = LoadFile(test::SourcePath("assets/characters/performer.glb"));
  const Character source = Build(sourceAsset);
  const float torsoPitch = 1.3f;
  float worstBaseline = 0.0f;
  for (float handHeight : {0.0f, 0.05f}) {
    const float armAngle = ArmAngleForHandHeight(source, torsoPitch, 0.0f, handHeight);
    const std::vector<Transform> pose = AllFoursPose(source, torsoPitch, armAngle, 0.0f);
    const FloorHeights s = HeightsAboveFloor(source, pose);
    for (int side = 0; side < 2; ++side) {
      ASSERT_NEAR(s.knee[side], 0.0f, 1e-3f) << "the fixture: knees on the floor";
      ASSERT_NEAR(s.hand[side], handHeight, 1e-3f) << "the fixture: hands at their height";
    }
    for (const char* name : {"child", "alien", "woman", "bighead", "longarms"}) {
      const Character target = Build(LoadFile(test::SourcePath(std::string("assets/characters/") + name + ".glb")));
      auto map = BuildBaseRetargetMap(source, target);
      ASSERT_TRUE(map.ok()) << map.message();
      const float ratio = map->hipsHeightRatio;
      FloorHeights t[2];
      for (int m = 0; m < 2; ++m) {
        RetargetOptions options;
        options.mode = m == 0 ? RetargetMode::kEgocentric : RetargetMode::kBaseline;
        auto r = Retargeter::Create(source, target, options);
        ASSERT_TRUE(r.ok()) << r.message();
        std::vector<Transform> out(target.skeleton.jointCount());
        for (int f = 0; f < 3; ++f) ASSERT_OK((*r)->Retarget(pose, out));  // a held pose
        t[m] = HeightsAboveFloor(target, out);
      }
      for (int side = 0; side < 2; ++side) {
        std::printf("hands %.0f cm up onto %-8s side %d: knee %.2f cm (baseline %.2f), hand %.2f cm "
                    "(wanted %.2f, baseline %.2f), arm at %.1f %% of its length\n",
                    100 * handHeight, name, side, 100 * t[0].knee[side], 100 * t[1].knee[side],
                    100 * t[0].hand[side], 100 * ratio * s.hand[side], 100 * t[1].hand[side],
                    100 * t[0].armExtension[side]);
        EXPECT_NEAR(t[0].knee[side], ratio * s.knee[side], 0.005f) << name << " side " << side;
        const float handGoal = ratio * s.hand[side];
        if (t[0].armExtension[side] < 0.99f) {
          EXPECT_NEAR(t[0].hand[side], handGoal, 0.005f) << name << " side " << side;
        } else {  // out of the arm's reach: above the goal, nearer than the baseline
          EXPECT_GT(t[0].hand[side], handGoal - 0.005f) << name << " side " << side;
          EXPECT_LT(std::fabs(t[0].hand[side] - handGoal), std::fabs(t[1].hand[side] - handGoal)) << name;
        }
        EXPECT_GT(t[0].knee[side], -0.005f) << name;
        EXPECT_GT(t[0].hand[side], -0.005f) << name;
        worstBaseline = std::max({worstBaseline, std::fabs(t[1].knee[side] - ratio * s.knee[side]),
                                  std::fabs(t[1].hand[side] - ratio * s.hand[side])});
      }
    }
  }
  std::printf("the baseline's worst knee or hand miss: %.2f cm\n", 100 * worstBaseline);
  EXPECT_GT(worstBaseline, 0.02f);  // what the floor element corrects
}

}  // namespace
}  // namespace egomap
