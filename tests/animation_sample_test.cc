// SampleClip (glTF 2.0 Appendix C interpolation), frameCount, FormatName and SkinJoints.
#include <cmath>
#include <limits>
#include <vector>

#include "egomap/asset.h"
#include "test_util.h"

namespace egomap {
namespace {

Skeleton TwoJoints() {
  RawSkeleton raw;
  RawJoint root;
  root.name = "root";
  root.restLocal.translation = glm::vec3(0, 1, 0);
  RawJoint child;
  child.name = "child";
  child.restLocal.translation = glm::vec3(0, 0.5f, 0);
  child.restLocal.scale = glm::vec3(2.0f);
  root.children.push_back(child);
  raw.roots.push_back(root);
  return *BuildSkeleton(raw);
}

Track MakeTrack(int joint, TrackPath path, Interpolation interpolation, std::vector<float> times,
                std::vector<glm::vec4> values) {
  Track t;
  t.joint = joint;
  t.path = path;
  t.interpolation = interpolation;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}

glm::vec4 Xyzw(const glm::quat& q) { return glm::vec4(q.x, q.y, q.z, q.w); }

TEST(AnimationSample, LinearTranslationAndUntrackedJoints) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.duration = 1.0f;
  clip.tracks.push_back(MakeTrack(0, TrackPath::kTranslation, Interpolation::kLinear, {0, 1},
                                  {{0, 0, 0, 0}, {2, 4, 6, 0}}));
  std::vector<Transform> local(2);
  ASSERT_OK(SampleClip(s, clip, 0.25f, local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 0.5f);
  EXPECT_FLOAT_EQ(local[0].translation.y, 1.0f);
  EXPECT_FLOAT_EQ(local[0].translation.z, 1.5f);
  // The child has no track: it keeps its rest transform.
  EXPECT_FLOAT_EQ(local[1].translation.y, 0.5f);
  EXPECT_FLOAT_EQ(local[1].scale.z, 2.0f);
}

TEST(AnimationSample, RotationSlerpTakesTheShortestPath) {
  Skeleton s = TwoJoints();
  const glm::quat quarter = glm::angleAxis(glm::half_pi<float>(), glm::vec3(0, 1, 0));
  for (float sign : {1.0f, -1.0f}) {
    SCOPED_TRACE(sign);
    AnimationClip clip;
    clip.duration = 2.0f;
    // -q is the same rotation; interpolating towards it must still turn 45 degrees, not 135.
    clip.tracks.push_back(MakeTrack(1, TrackPath::kRotation, Interpolation::kLinear, {0, 2},
                                    {{0, 0, 0, 1}, Xyzw(quarter) * sign}));
    std::vector<Transform> local(2);
    ASSERT_OK(SampleClip(s, clip, 1.0f, local));
    const glm::quat& q = local[1].rotation;
    EXPECT_NEAR(AngleOf(q), glm::quarter_pi<float>(), 1e-5f);
    EXPECT_NEAR(std::fabs(q.y), std::sin(glm::pi<float>() / 8), 1e-6f);
    EXPECT_NEAR(glm::length(q), 1.0f, 1e-6f);
    // Slerp has constant angular speed: at a quarter of the way, 22.5 degrees.
    ASSERT_OK(SampleClip(s, clip, 0.5f, local));
    EXPECT_NEAR(AngleOf(local[1].rotation), glm::pi<float>() / 8, 1e-5f);
  }
}

TEST(AnimationSample, StepHoldsThePreviousKey) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.duration = 2.0f;
  clip.tracks.push_back(MakeTrack(1, TrackPath::kScale, Interpolation::kStep, {0, 1, 2},
                                  {{1, 1, 1, 0}, {3, 3, 3, 0}, {5, 5, 5, 0}}));
  std::vector<Transform> local(2);
  ASSERT_OK(SampleClip(s, clip, 0.999f, local));
  EXPECT_FLOAT_EQ(local[1].scale.x, 1.0f);
  ASSERT_OK(SampleClip(s, clip, 1.0f, local));
  EXPECT_FLOAT_EQ(local[1].scale.x, 3.0f);
  ASSERT_OK(SampleClip(s, clip, 1.5f, local));
  EXPECT_FLOAT_EQ(local[1].scale.y, 3.0f);
}

TEST(AnimationSample, CubicSplineTangentsAreScaledByKeySpacing) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.duration = 2.0f;
  // Keys (in, value, out): x from 0 to 1 over 2 s, out-tangent 2 at key 0, in-tangent 3 at key 1.
  clip.tracks.push_back(MakeTrack(
      0, TrackPath::kTranslation, Interpolation::kCubicSpline, {0, 2},
      {{0, 0, 0, 0}, {0, 0, 0, 0}, {2, 0, 0, 0}, {3, 0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}}));
  std::vector<Transform> local(2);
  ASSERT_OK(SampleClip(s, clip, 1.0f, local));
  // u = 0.5, dt = 2: h10 = 0.125, h01 = 0.5, h11 = -0.125 ->
  // 0.125 * (2 * 2) + 0.5 * 1 - 0.125 * (3 * 2) = 0.25.
  EXPECT_NEAR(local[0].translation.x, 0.25f, 1e-6f);
  ASSERT_OK(SampleClip(s, clip, 0.5f, local));
  // u = 0.25: h10 = 0.140625, h01 = 0.15625, h11 = -0.046875 -> 0.5625 + 0.15625 - 0.28125.
  EXPECT_NEAR(local[0].translation.x, 0.4375f, 1e-6f);
  ASSERT_OK(SampleClip(s, clip, 2.0f, local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 1.0f);
}

TEST(AnimationSample, CubicSplineRotationIsNormalized) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.duration = 1.0f;
  const glm::quat quarter = glm::angleAxis(glm::half_pi<float>(), glm::vec3(1, 0, 0));
  clip.tracks.push_back(MakeTrack(
      1, TrackPath::kRotation, Interpolation::kCubicSpline, {0, 1},
      {{0, 0, 0, 0}, {0, 0, 0, 1}, {0, 0, 0, 0}, {0, 0, 0, 0}, Xyzw(quarter), {0, 0, 0, 0}}));
  std::vector<Transform> local(2);
  ASSERT_OK(SampleClip(s, clip, 0.5f, local));
  EXPECT_NEAR(glm::length(local[1].rotation), 1.0f, 1e-6f);
  // Zero tangents: the midpoint blend is (q0 + q1) / 2, normalised, i.e. 45 degrees about x.
  EXPECT_NEAR(AngleOf(local[1].rotation), glm::quarter_pi<float>(), 1e-5f);
}

TEST(AnimationSample, TimeIsClampedToTheClip) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.duration = 3.0f;
  clip.tracks.push_back(MakeTrack(0, TrackPath::kTranslation, Interpolation::kLinear, {1, 2},
                                  {{1, 0, 0, 0}, {2, 0, 0, 0}}));
  std::vector<Transform> local(2);
  ASSERT_OK(SampleClip(s, clip, -5.0f, local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 1.0f);  // before the first key: the first value
  ASSERT_OK(SampleClip(s, clip, 2.5f, local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 2.0f);  // after the last key: the last value
  ASSERT_OK(SampleClip(s, clip, 1e9f, local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 2.0f);
  ASSERT_OK(SampleClip(s, clip, std::numeric_limits<float>::quiet_NaN(), local));
  EXPECT_FLOAT_EQ(local[0].translation.x, 1.0f);
}

TEST(AnimationSample, FailuresWriteNothing) {
  Skeleton s = TwoJoints();
  AnimationClip clip;
  clip.name = "bad";
  clip.duration = 1.0f;
  std::vector<Transform> wrongSize(3);
  Status st = SampleClip(s, clip, 0.0f, wrongSize);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("3 transforms, the skeleton has 2 joints"), std::string::npos);

  clip.tracks.push_back(
      MakeTrack(7, TrackPath::kScale, Interpolation::kLinear, {0}, {{1, 1, 1, 0}}));
  std::vector<Transform> local(2);
  local[0].translation = glm::vec3(42.0f);
  st = SampleClip(s, clip, 0.0f, local);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("track 0 targets joint 7"), std::string::npos) << st.message();
  EXPECT_FLOAT_EQ(local[0].translation.x, 42.0f);

  clip.tracks[0] = MakeTrack(0, TrackPath::kScale, Interpolation::kCubicSpline, {0, 1},
                             {{1, 1, 1, 0}, {1, 1, 1, 0}});
  st = SampleClip(s, clip, 0.0f, local);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("2 keys and 2 values"), std::string::npos) << st.message();
}

TEST(AnimationSample, FrameCountIncludesBothEnds) {
  AnimationClip clip;
  clip.duration = 2.0f;
  clip.frameRate = 30.0f;
  EXPECT_EQ(clip.frameCount(), 61);
  clip.duration = 1.25f;
  clip.frameRate = 24.0f;
  EXPECT_EQ(clip.frameCount(), 31);
  clip.duration = 3.42f;
  clip.frameRate = 30.0f;
  EXPECT_EQ(clip.frameCount(), 104);  // 102.6 intervals: one more frame reaches the end
  clip.duration = 947.0f / 120.0f;    // a 948-frame BVH at 120 fps
  clip.frameRate = 120.0f;
  EXPECT_EQ(clip.frameCount(), 948);
  clip.duration = 0.0f;
  EXPECT_EQ(clip.frameCount(), 1);
  clip.duration = std::numeric_limits<float>::infinity();
  EXPECT_EQ(clip.frameCount(), 1);
}

TEST(AssetHelpers, FormatNamesAndSkinJoints) {
  EXPECT_STREQ(FormatName(Format::kGltf), "gltf");
  EXPECT_STREQ(FormatName(Format::kVrm), "vrm");
  EXPECT_STREQ(FormatName(Format::kBvh), "bvh");
  EXPECT_STREQ(FormatName(Format::kVrma), "vrma");
  Asset asset;
  asset.skeleton = TwoJoints();
  EXPECT_EQ(asset.SkinJoints(), (std::vector<int>{0, 1}));  // no skin: every joint
  Skin a, b;
  a.joints = {1};
  b.joints = {1, 0};
  asset.skins = {a, b};
  EXPECT_EQ(asset.SkinJoints(), (std::vector<int>{1, 0}));  // union, first-seen order
}

}  // namespace
}  // namespace egomap
