// The retargeter end to end on synthetic characters: the METHOD.md section 8 identities and the
// no-allocation-per-frame rule.
#include "egomap/retargeter.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/skin_contacts.h"
#include "test_util.h"

// Counts heap allocations so a test can assert that Retarget() makes none. The replacements pair
// malloc with free on purpose; GCC's -Wmismatched-new-delete cannot see that both sides are ours.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
namespace {
std::atomic<long> gAllocations{0};
}
void* operator new(std::size_t size) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every operator new
// that can meet our operator delete must come from malloc, or ASan reports a mismatch.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(size ? size : 1);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace egomap {
namespace {

using test::MakeSyntheticHumanoid;
using test::SyntheticHumanoidOptions;

Character Build(const SyntheticHumanoidOptions& o) {
  auto c = BuildCharacter(MakeSyntheticHumanoid(o), {});
  EXPECT_TRUE(c.ok()) << c.message();
  return *c;
}

// Hands near the body: the right hand on the belly, the left forearm across the chest.
std::vector<Transform> ContactPose(const Character& c) {
  std::vector<Transform> local = c.restLocal;
  auto turn = [&](HumanBone b, float degrees, glm::vec3 axis) {
    int j = c.humanoid[b];
    local[j].rotation = glm::normalize(local[j].rotation *
                                       glm::angleAxis(glm::radians(degrees), glm::normalize(axis)));
  };
  turn(HumanBone::kRightUpperArm, 70, {0, 0, 1});
  turn(HumanBone::kRightLowerArm, 100, {0, 1, 0});
  turn(HumanBone::kLeftUpperArm, -60, {0, 0, 1});
  turn(HumanBone::kLeftLowerArm, -110, {0, 1, 0});
  // Joint frames have +X along the bone: bend about Z.
  turn(HumanBone::kLeftUpperLeg, 20, {0, 0, 1});
  turn(HumanBone::kLeftLowerLeg, -30, {0, 0, 1});
  return local;
}

std::vector<glm::mat4> Globals(const Character& c, const std::vector<Transform>& local) {
  std::vector<glm::mat4> g(c.skeleton.jointCount());
  EXPECT_TRUE(ComputeGlobalMatrices(c.skeleton, local, g).ok());
  return g;
}

TEST(Retargeter, SourceEqualsTargetGivesTheMotionBack) {
  Character c = Build({});
  auto r = Retargeter::Create(c, c, {});
  ASSERT_OK(r);
  std::vector<Transform> pose = ContactPose(c), out(c.skeleton.jointCount());
  ASSERT_OK((*r)->Retarget(pose, out));
  auto expected = Globals(c, pose), got = Globals(c, out);
  for (int b = 0; b < kHumanBoneCount; ++b) {
    int j = c.resolvedJoint[b];
    EXPECT_LT(AngleOf(glm::inverse(RotationOf(expected[j])) * RotationOf(got[j])), 1e-3f)
        << HumanBoneName(static_cast<HumanBone>(b));
    EXPECT_LT(glm::length(PositionOf(expected[j]) - PositionOf(got[j])), 1e-4f)
        << HumanBoneName(static_cast<HumanBone>(b));
  }
}

TEST(Retargeter, UniformlyScaledTargetGivesTheMotionScaled) {
  Character source = Build({});
  SyntheticHumanoidOptions big;
  big.scale = 0.7f;
  Character target = Build(big);
  auto r = Retargeter::Create(source, target, {});
  ASSERT_OK(r);
  std::vector<Transform> pose = ContactPose(source), out(target.skeleton.jointCount());
  ASSERT_OK((*r)->Retarget(pose, out));
  auto src = Globals(source, pose), got = Globals(target, out);
  for (int b = 0; b < kHumanBoneCount; ++b) {
    glm::vec3 expected = PositionOf(src[source.resolvedJoint[b]]) * 0.7f;
    EXPECT_LT(glm::length(expected - PositionOf(got[target.resolvedJoint[b]])), 1e-3f)
        << HumanBoneName(static_cast<HumanBone>(b));
  }
}

TEST(Retargeter, NoHeapAllocationPerFrame) {
  Character source = Build({});
  SyntheticHumanoidOptions other;
  other.armLengthFactor = 1.2f;
  other.scale = 0.8f;
  Character target = Build(other);
  RetargetOptions options;
  options.debug = true;
  auto r = Retargeter::Create(source, target, options);
  ASSERT_OK(r);
  std::vector<Transform> pose = ContactPose(source), out(target.skeleton.jointCount());
  ASSERT_OK((*r)->Retarget(pose, out));  // first frame may size nothing; still measured below
  long before = gAllocations.load();
  for (int i = 0; i < 10; ++i) ASSERT_OK((*r)->Retarget(pose, out));
  EXPECT_EQ(gAllocations.load() - before, 0);
}

// The shipped folded arms (its performer as the source) and the child.
void LoadFoldedArmsOntoTheChild(Expected<Asset>* motion, Expected<Character>* source,
                                Expected<Character>* target) {
  *motion = LoadAsset(test::ReadBytes(test::SourcePath("assets/motions/arms_crossed.glb")), {});
  const Expected<Asset> child =
      LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")), {});
  if (!motion->ok() || !child.ok()) return;
  *source = BuildCharacter(**motion, {});
  *target = BuildCharacter(*child, {});
}

// Folded arms onto the child at 2 s: `options` must change `bone`'s output against `other`
// (so the option's code runs), then ten frames with `options` allocate nothing.
void ExpectFoldedArmsAllocateNothing(const RetargetOptions& options, const RetargetOptions& other,
                                     HumanBone bone) {
  Expected<Asset> motion = Status::Error("not loaded");
  Expected<Character> source = Status::Error("not loaded"), target = Status::Error("not loaded");
  LoadFoldedArmsOntoTheChild(&motion, &source, &target);
  ASSERT_OK(motion);
  ASSERT_OK(source);
  ASSERT_OK(target);
  auto r = Retargeter::Create(*source, *target, options);
  auto s = Retargeter::Create(*source, *target, other);
  ASSERT_OK(r);
  ASSERT_OK(s);
  std::vector<Transform> pose(source->skeleton.jointCount());
  std::vector<Transform> out(target->skeleton.jointCount()), outOther(out.size());
  ASSERT_OK(SampleClip(source->skeleton, motion->clips[0], 2.0f, pose));  // arms folded
  ASSERT_OK((*r)->Retarget(pose, out));
  ASSERT_OK((*s)->Retarget(pose, outOther));
  EXPECT_NE(out[target->humanoid[bone]].rotation, outOther[target->humanoid[bone]].rotation);
  long before = gAllocations.load();
  for (int i = 0; i < 10; ++i) ASSERT_OK((*r)->Retarget(pose, out));
  EXPECT_EQ(gAllocations.load() - before, 0);
}

// The same on the shipped folded arms onto the child, where the arm pair refinement and its
// second limb IK run on every held frame (the output differs from the one without it).
TEST(Retargeter, NoHeapAllocationPerFrameWithTheArmPairRefinement) {
  RetargetOptions alone;
  alone.armPair = false;
  ExpectFoldedArmsAllocateNothing({}, alone, HumanBone::kLeftUpperArm);
}

// The same with the hands' and feet's own extent (effectorExtent, off by default): the extents in
// the coordinates, the denormalisation's radii and floor, the anchor (the output differs).
TEST(Retargeter, NoHeapAllocationPerFrameWithTheEffectorExtent) {
  RetargetOptions extent;
  extent.effectorExtent = true;
  ExpectFoldedArmsAllocateNothing(extent, {}, HumanBone::kLeftLowerArm);
}

// The reach lean (reach_lean.h) on the shipped sitting_hands_on_knees onto the alien, hands on the
// knees: the trunk leans (the output differs from the one without it), re-posed in the second
// pass, with no allocation.
TEST(Retargeter, NoHeapAllocationPerFrameWithTheReachLean) {
  auto motion =
      LoadAsset(test::ReadBytes(test::SourcePath("assets/motions/sitting_hands_on_knees.glb")), {});
  auto alien = LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/alien.glb")), {});
  ASSERT_OK(motion);
  ASSERT_OK(alien);
  auto source = BuildCharacter(*motion, {});
  auto target = BuildCharacter(*alien, {});
  ASSERT_OK(source);
  ASSERT_OK(target);
  RetargetOptions upright;
  upright.reachLean = false;
  auto r = Retargeter::Create(*source, *target, {});
  auto s = Retargeter::Create(*source, *target, upright);
  ASSERT_OK(r);
  ASSERT_OK(s);
  std::vector<Transform> pose(source->skeleton.jointCount());
  std::vector<Transform> out(target->skeleton.jointCount()), outUpright(out.size());
  ASSERT_OK(SampleClip(source->skeleton, motion->clips[0], 80.0f / 30.0f, pose));  // on the knees
  ASSERT_OK((*r)->Retarget(pose, out));
  ASSERT_OK((*s)->Retarget(pose, outUpright));
  const int spine = target->humanoid[HumanBone::kSpine];
  EXPECT_GT(AngleOf(glm::inverse(out[spine].rotation) * outUpright[spine].rotation), 0.1f);
  long before = gAllocations.load();
  for (int i = 0; i < 10; ++i) ASSERT_OK((*r)->Retarget(pose, out));
  EXPECT_EQ(gAllocations.load() - before, 0);
}

// The skin contact metric (skin_contacts.h) on the same folded arms onto the child's skin: no
// allocation per measured frame once the evaluator exists, and the frame has contacts to measure.
TEST(Retargeter, NoHeapAllocationPerFrameInTheSkinContactMetric) {
  Expected<Asset> motion = Status::Error("not loaded");
  Expected<Character> source = Status::Error("not loaded"), target = Status::Error("not loaded");
  LoadFoldedArmsOntoTheChild(&motion, &source, &target);
  ASSERT_OK(motion);
  ASSERT_OK(source);
  ASSERT_OK(target);
  const Expected<Asset> child =
      LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")), {});
  ASSERT_OK(child);
  auto r = Retargeter::Create(*source, *target, {});
  ASSERT_OK(r);
  auto evaluator = SkinContactEvaluator::Create(*source, &*motion, *target, &*child);
  ASSERT_OK(evaluator);
  EXPECT_TRUE(evaluator->source().isSkin());
  EXPECT_TRUE(evaluator->target().isSkin());
  std::vector<Transform> pose(source->skeleton.jointCount());
  std::vector<Transform> out(target->skeleton.jointCount());
  ASSERT_OK(SampleClip(source->skeleton, motion->clips[0], 2.0f, pose));  // arms folded
  ASSERT_OK((*r)->Retarget(pose, out));
  SkinContactFrame frame;
  ASSERT_OK(evaluator->Measure(pose, out, &frame));
  EXPECT_GT(frame.measured, 0);
  long before = gAllocations.load();
  for (int i = 0; i < 5; ++i) ASSERT_OK(evaluator->Measure(pose, out, &frame));
  EXPECT_EQ(gAllocations.load() - before, 0);
}

// Turning the whole source about the vertical turns the result with it (no stage may depend on a
// fixed world direction): the folded arms onto the child, every stage active, turned by 90
// degrees at three times of the clip.
TEST(Retargeter, TurningTheSourceTurnsTheResult) {
  Expected<Asset> motion = Status::Error("not loaded");
  Expected<Character> source = Status::Error("not loaded"), target = Status::Error("not loaded");
  LoadFoldedArmsOntoTheChild(&motion, &source, &target);
  ASSERT_OK(motion);
  ASSERT_OK(source);
  ASSERT_OK(target);
  auto r = Retargeter::Create(*source, *target, {});
  ASSERT_OK(r);
  const glm::quat turn = glm::angleAxis(1.5707963f, glm::vec3(0, 1, 0));
  std::vector<Transform> pose(source->skeleton.jointCount());
  std::vector<Transform> out(target->skeleton.jointCount()), outTurned(out.size());
  for (float time : {1.0f, 2.0f, 3.0f}) {
    ASSERT_OK(SampleClip(source->skeleton, motion->clips[0], time, pose));
    ASSERT_OK((*r)->Retarget(pose, out));
    std::vector<Transform> turned = pose;
    for (int j = 0; j < source->skeleton.jointCount(); ++j) {
      if (source->skeleton.parents[j] >= 0) continue;  // the roots carry the turn
      turned[j].rotation = turn * turned[j].rotation;
      turned[j].translation = turn * turned[j].translation;
    }
    ASSERT_OK((*r)->Retarget(turned, outTurned));
    std::vector<glm::mat4> g(out.size()), gTurned(out.size());
    ASSERT_OK(ComputeGlobalMatrices(target->skeleton, out, g));
    ASSERT_OK(ComputeGlobalMatrices(target->skeleton, outTurned, gTurned));
    float worst = 0.0f;
    for (size_t j = 0; j < g.size(); ++j)
      worst = std::max(worst, glm::length(turn * glm::vec3(g[j][3]) - glm::vec3(gTurned[j][3])));
    EXPECT_LT(worst, 1e-4f) << "at " << time << " s";
  }
}

TEST(Retargeter, RejectsWrongPoseSizeAndNaN) {
  Character c = Build({});
  auto r = Retargeter::Create(c, c, {});
  ASSERT_OK(r);
  std::vector<Transform> shortPose(3), out(c.skeleton.jointCount());
  Status st = (*r)->Retarget(shortPose, out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("has 3 joints"), std::string::npos) << st.message();
  std::vector<Transform> pose = c.restLocal;
  pose[5].rotation.x = std::nanf("");
  st = (*r)->Retarget(pose, out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("non-finite"), std::string::npos) << st.message();
}

// Finite joints whose world positions overflow: the per-frame finite check fails, so the stages
// run their full Validate() and the frame is refused with its message (not a non-finite output).
TEST(Retargeter, OverflowingFiniteSourceIsRefusedByTheStagesValidate) {
  Character c = Build({});
  auto r = Retargeter::Create(c, c, {});
  ASSERT_OK(r);
  std::vector<Transform> pose = c.restLocal, out(c.skeleton.jointCount());
  pose[c.humanoid[HumanBone::kSpine]].scale = glm::vec3(1e20f);
  pose[c.humanoid[HumanBone::kChest]].scale = glm::vec3(1e20f);
  const Status st = (*r)->Retarget(pose, out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("ComputeEgocentricCoordinates: pose."), std::string::npos)
      << st.message();
}

TEST(Retargeter, BaselineModeEqualsTheBaseRetarget) {
  Character source = Build({});
  SyntheticHumanoidOptions other;
  other.armLengthFactor = 0.8f;
  Character target = Build(other);
  RetargetOptions options;
  options.mode = RetargetMode::kBaseline;
  auto r = Retargeter::Create(source, target, options);
  ASSERT_OK(r);
  std::vector<Transform> pose = ContactPose(source), out(target.skeleton.jointCount());
  ASSERT_OK((*r)->Retarget(pose, out));
  // Rotation transfer: the target's canonical rotations equal the source's.
  auto src = Globals(source, pose), got = Globals(target, out);
  for (HumanBone b :
       {HumanBone::kLeftUpperArm, HumanBone::kRightLowerArm, HumanBone::kLeftLowerLeg}) {
    glm::quat qs =
        RotationOf(src[source.resolvedJoint[Index(b)]]) * source.jointToCanonical[Index(b)];
    glm::quat qt =
        RotationOf(got[target.resolvedJoint[Index(b)]]) * target.jointToCanonical[Index(b)];
    EXPECT_LT(AngleOf(glm::inverse(qs) * qt), 1e-4f) << HumanBoneName(b);
  }
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Every option out of its range is refused by Create with the option's name.
TEST(Retargeter, CreateRejectsOptionsOutOfRange) {
  Character c = Build({});
  auto expectRefused = [&](const RetargetOptions& options, const char* fragment) {
    auto r = Retargeter::Create(c, c, options);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find(fragment), std::string::npos) << r.message();
  };
  RetargetOptions o;
  o.epsilon = 0.0f;
  expectRefused(o, "epsilon must be a positive finite number");
  o = {};
  o.passes = 5;
  expectRefused(o, "passes must be 1 to 4");
  for (float step : {0.0f, 1.5f, NAN}) {
    o = {};
    o.passStep = step;
    expectRefused(o, "passStep must be in (0, 1]");
  }
  for (float cutoff : {-0.1f, 0.5f, NAN}) {
    o = {};
    o.importanceCutoff = cutoff;
    expectRefused(o, "importanceCutoff must be in [0, 0.5)");
  }
  o = {};
  o.importanceCutoff = 0.0f;  // the paper's blend of every entry
  EXPECT_OK(Retargeter::Create(c, c, o));
  // docs/choices.md "Importance cutoff": on by default.
  EXPECT_EQ(RetargetOptions().importanceCutoff, 1e-4f);
}

}  // namespace
}  // namespace egomap
