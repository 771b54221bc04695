// BVH loader and writer: the shared BVH files, Euler orders, conventions, malformed
// input with exact messages, and write -> read round trips.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

constexpr float kPi = 3.14159265358979f;

Expected<Asset> LoadText(const std::string& text, const LoadOptions& options = {}) {
  return LoadBvh(Span<const uint8_t>(reinterpret_cast<const uint8_t*>(text.data()), text.size()),
                 options);
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

std::vector<glm::vec3> WorldPositions(const Skeleton& skeleton,
                                      const std::vector<Transform>& local) {
  std::vector<glm::mat4> g(skeleton.jointCount());
  EXPECT_OK(ComputeGlobalMatrices(skeleton, local, g));
  std::vector<glm::vec3> p;
  for (const glm::mat4& m : g) p.push_back(PositionOf(m));
  return p;
}

std::vector<Transform> Sample(const Asset& asset, float time) {
  std::vector<Transform> local(asset.skeleton.jointCount());
  EXPECT_OK(SampleClip(asset.skeleton, asset.clips[0], time, local));
  return local;
}

float LowestY(const std::vector<glm::vec3>& p) {
  float y = 1e30f;
  for (const glm::vec3& v : p) y = std::min(y, v.y);
  return y;
}

// End Sites are loaded as leaf joints named "<parent>_end".
bool IsEndSite(const Skeleton& s, int j) {
  int p = s.parents[j];
  if (p < 0) return false;
  for (int c = 0; c < s.jointCount(); ++c)
    if (s.parents[c] == j) return false;
  return s.names[j].rfind(s.names[p] + "_end", 0) == 0;
}

int RealJointCount(const Skeleton& s) {
  int n = 0;
  for (int j = 0; j < s.jointCount(); ++j) n += IsEndSite(s, j) ? 0 : 1;
  return n;
}

const Track* FindTrack(const AnimationClip& clip, int joint, TrackPath path) {
  for (const Track& t : clip.tracks)
    if (t.joint == joint && t.path == path) return &t;
  return nullptr;
}

glm::quat TrackQuat(const Track& t, int key) {
  const glm::vec4& v = t.values[key];
  return QuatFromXyzw(v.x, v.y, v.z, v.w);
}

float RotationDistance(const glm::quat& a, const glm::quat& b) {
  return AngleOf(glm::normalize(glm::inverse(a) * b));
}

// ---------------------------------------------------------------------------------------------
// The shared files (SOURCES.md section 2).

struct SharedBvh {
  const char* path;
  int realJoints;
  int frames;
  float fps;
  const char* units;
  const char* head;
  float minHip, maxHip;  // frame-0 hip height in metres
  enum Rest { kZero, kFirst, kFirstWarned } rest;
};

const SharedBvh kShared[] = {
    {"motions/rltonoli_source_animation-boca.bvh", 30, 948, 120, "cm", "Head", 0.88f, 1.0f,
     SharedBvh::kFirst},
    {"motions/rltonoli_source_animation-entender.bvh", 30, 647, 120, "cm", "Head", 0.88f, 1.0f,
     SharedBvh::kFirst},
    {"motions/cmu_01_01_cgspeed_assimp.bvh", 31, 2752, 120, "cmu", "Head", 0.9f, 1.05f,
     SharedBvh::kZero},
    {"motions/cmu_02_10_wash_self_iclone-ccrig.bvh", 100, 1323, 60, "cm", "CC_Base_Head", 0.95f,
     1.1f, SharedBvh::kFirstWarned},
    {"motions/cmu_05_03_folding_arms_iclone-ccrig.bvh", 100, 216, 60, "cm", "CC_Base_Head", 0.85f,
     1.1f, SharedBvh::kFirstWarned},
    {"motions/cmu_05_04_folding_arms_iclone-ccrig.bvh", 100, 600, 60, "cm", "CC_Base_Head", 0.85f,
     1.1f, SharedBvh::kFirstWarned},
    {"characters/rltonoli_target_skeleton.bvh", 131, 1, 120, "cm", "head", 0.7f, 0.9f,
     SharedBvh::kFirst},
};

TEST(BvhIoShared, EveryFileLoadsStandingOnTheFloor) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const SharedBvh& file : kShared) {
    SCOPED_TRACE(file.path);
    LoadOptions options;
    options.name = file.path;
    Expected<Asset> asset = LoadBvh(test::ReadBytes(test::SharedData(file.path)), options);
    ASSERT_OK(asset);
    const Skeleton& s = asset->skeleton;
    EXPECT_EQ(asset->format, Format::kBvh);
    EXPECT_EQ(RealJointCount(s), file.realJoints);
    ASSERT_EQ(asset->clips.size(), 1u);
    const AnimationClip& clip = asset->clips[0];
    EXPECT_EQ(clip.frameCount(), file.frames);
    EXPECT_FLOAT_EQ(clip.frameRate, file.fps);
    EXPECT_NEAR(clip.duration, (file.frames - 1) / file.fps, 1e-4f);
    EXPECT_EQ(asset->units, file.units);
    EXPECT_EQ(clip.name + ".bvh", file.path + std::string(file.path).rfind('/') + 1);
    ASSERT_EQ(asset->bindLocal.size(), s.restLocal.size());
    for (int j = 0; j < s.jointCount(); ++j) {
      EXPECT_EQ(asset->bindLocal[j].translation, s.restLocal[j].translation);
      EXPECT_EQ(asset->bindLocal[j].rotation, s.restLocal[j].rotation);
    }

    // One rotation track per real joint, one translation track (the root's).
    int rotations = 0, translations = 0;
    for (const Track& t : clip.tracks) {
      EXPECT_EQ(t.interpolation, Interpolation::kLinear);
      EXPECT_EQ(static_cast<int>(t.times.size()), file.frames);
      (t.path == TrackPath::kRotation ? rotations : translations) += 1;
    }
    EXPECT_EQ(rotations, file.realJoints);
    EXPECT_EQ(translations, 1);

    std::vector<glm::vec3> frame0 = WorldPositions(s, Sample(*asset, 0.0f));
    EXPECT_NEAR(LowestY(frame0), 0.0f, 0.02f);
    const float hip = frame0[0].y;
    EXPECT_GT(hip, file.minHip);
    EXPECT_LT(hip, file.maxHip);
    int head = s.FindJoint(file.head);
    ASSERT_GE(head, 0);
    EXPECT_GT(frame0[head].y, hip + 0.3f);
    EXPECT_LT(frame0[head].y, 1.8f);

    // The rest pose stands on the floor too, and is the documented choice.
    std::vector<glm::vec3> rest = WorldPositions(s, s.restLocal);
    EXPECT_NEAR(LowestY(rest), 0.0f, 1e-4f);
    EXPECT_GT(rest[head].y, rest[0].y + 0.3f);
    bool warned = false;
    for (const std::string& w : asset->warnings)
      if (w.find("not a T-pose") != std::string::npos) warned = true;
    EXPECT_EQ(warned, file.rest == SharedBvh::kFirstWarned);
    std::vector<Transform> first = Sample(*asset, 0.0f);
    for (int j = 0; j < s.jointCount(); ++j) {
      const glm::quat expected =
          file.rest == SharedBvh::kZero ? glm::quat(1, 0, 0, 0) : first[j].rotation;
      EXPECT_LT(RotationDistance(s.restLocal[j].rotation, expected), 1e-4f) << s.names[j];
    }
  }
}

TEST(BvhIoShared, RootChannelConventions) {
  EGOMAP_REQUIRE_SHARED_DATA();
  // rltonoli: absolute root positions (the OFFSET is frame 0's position, SOURCES.md 2); reading
  // them as relative would move the hips sideways by the OFFSET.
  std::vector<uint8_t> boca =
      test::ReadBytes(test::SharedData("motions/rltonoli_source_animation-boca.bvh"));
  Expected<Asset> detected = LoadBvh(boca);
  ASSERT_OK(detected);
  std::vector<glm::vec3> p = WorldPositions(detected->skeleton, Sample(*detected, 0.0f));
  EXPECT_NEAR(p[0].x, 0.0403046f, 1e-5f);
  EXPECT_NEAR(p[0].z, -0.0229783f, 1e-5f);
  LoadOptions relative;
  relative.bvhRootMode = 2;
  Expected<Asset> forced = LoadBvh(boca, relative);
  ASSERT_OK(forced);
  p = WorldPositions(forced->skeleton, Sample(*forced, 0.0f));
  EXPECT_NEAR(p[0].x, 2 * 0.0403046f, 1e-5f);
  // The 6 channels of the non-root joints equal their OFFSETs: no translation tracks for them.
  const Skeleton& s = detected->skeleton;
  int spine = s.FindJoint("Spine");
  ASSERT_GE(spine, 0);
  EXPECT_EQ(FindTrack(detected->clips[0], spine, TrackPath::kTranslation), nullptr);
  EXPECT_NEAR(s.restLocal[spine].translation.y, 0.110026f, 1e-6f);
  EXPECT_NEAR(s.restLocal[spine].translation.z, -0.0228207f, 1e-6f);

  // CC3: relative root positions; the hips are at about OFFSET + 6 cm above the file's origin.
  Expected<Asset> cc3 =
      LoadBvh(test::ReadBytes(test::SharedData("motions/cmu_05_03_folding_arms_iclone-ccrig.bvh")));
  ASSERT_OK(cc3);
  const Track* root = FindTrack(cc3->clips[0], 0, TrackPath::kTranslation);
  ASSERT_NE(root, nullptr);
  // Frame 0 root channels are (0.411582, -4.116539, -0.957186) cm relative to (0, 105.21, 0).
  EXPECT_NEAR(root->values[0].x, 0.00411582f, 1e-6f);
  EXPECT_NEAR(root->values[0].z, -0.00957186f + 0.00000021f, 1e-6f);
  EXPECT_NEAR(root->values[1].x - root->values[0].x, 0.0f, 0.01f);

  // CMU: 0.0564 m per unit; the zero pose is the rest (no warnings at all).
  Expected<Asset> cmu =
      LoadBvh(test::ReadBytes(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh")));
  ASSERT_OK(cmu);
  EXPECT_NEAR(cmu->unitScale, 0.0254f / 0.45f, 1e-6f);
  EXPECT_TRUE(cmu->warnings.empty());
  int leftLeg = cmu->skeleton.FindJoint("LeftLeg");
  ASSERT_GE(leftLeg, 0);
  EXPECT_NEAR(cmu->skeleton.restLocal[leftLeg].translation.x, 2.44811f * 0.0254f / 0.45f, 1e-6f);
}

TEST(BvhIoShared, RestPoseOptionsAreObeyed) {
  EGOMAP_REQUIRE_SHARED_DATA();
  std::vector<uint8_t> boca =
      test::ReadBytes(test::SharedData("motions/rltonoli_source_animation-boca.bvh"));
  LoadOptions zero;
  zero.bvhRestPose = BvhRestPose::kZeroRotation;
  Expected<Asset> a = LoadBvh(boca, zero);
  ASSERT_OK(a);
  for (const Transform& t : a->skeleton.restLocal) EXPECT_LT(AngleOf(t.rotation), 1e-6f);
  // The degenerate zero pose of rltonoli has the arms straight up (SOURCES.md 2).
  std::vector<glm::vec3> p = WorldPositions(a->skeleton, a->skeleton.restLocal);
  int hand = a->skeleton.FindJoint("RightHand"), head = a->skeleton.FindJoint("Head");
  EXPECT_GT(p[hand].y, p[head].y);

  std::vector<uint8_t> cmu =
      test::ReadBytes(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  LoadOptions first;
  first.bvhRestPose = BvhRestPose::kFirstFrame;
  Expected<Asset> b = LoadBvh(cmu, first);
  ASSERT_OK(b);
  std::vector<Transform> f0 = Sample(*b, 0.0f);
  int hipJoint = b->skeleton.FindJoint("LeftUpLeg");
  ASSERT_GE(hipJoint, 0);
  EXPECT_GT(AngleOf(b->skeleton.restLocal[hipJoint].rotation), 0.1f);  // frame 0 has -17 deg
  for (int j = 0; j < b->skeleton.jointCount(); ++j)
    EXPECT_LT(RotationDistance(b->skeleton.restLocal[j].rotation, f0[j].rotation), 1e-5f);
  // Forcing the unit scale wins over detection.
  LoadOptions inches;
  inches.bvhUnitScale = 0.0254f;
  Expected<Asset> c = LoadBvh(cmu, inches);
  ASSERT_OK(c);
  EXPECT_EQ(c->units, "inch");
  EXPECT_FLOAT_EQ(c->unitScale, 0.0254f);
}

// ---------------------------------------------------------------------------------------------
// Synthetic files.

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// A T-pose humanoid with the hips 97 file units above its toes times `s`, 6-channel root.
std::string HumanoidBvh(double s, const std::string& rootOffset = "0 0 0",
                        const std::string& firstRow = "") {
  std::vector<std::string> l = {
      "HIERARCHY", "ROOT Hips", "{", "OFFSET " + rootOffset,
      "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"};
  auto joint = [&](const std::string& name, double x, double y, double z) {
    l.push_back("JOINT " + name);
    l.push_back("{");
    l.push_back("OFFSET " + Num(x * s) + " " + Num(y * s) + " " + Num(z * s));
    l.push_back("CHANNELS 3 Zrotation Xrotation Yrotation");
  };
  auto endSite = [&](double x, double y, double z) {
    l.push_back("End Site");
    l.push_back("{");
    l.push_back("OFFSET " + Num(x * s) + " " + Num(y * s) + " " + Num(z * s));
    l.push_back("}");
  };
  joint("Spine", 0, 10, 0);
  joint("Head", 0, 50, 0);
  endSite(0, 15, 0);
  l.push_back("}");
  for (int side = 0; side < 2; ++side) {
    double x = side == 0 ? 1 : -1;
    std::string n = side == 0 ? "Left" : "Right";
    joint(n + "Arm", 15 * x, 35, 0);
    joint(n + "ForeArm", 28 * x, 0, 0);
    joint(n + "Hand", 25 * x, 0, 0);
    endSite(10 * x, 0, 0);
    l.push_back("}");
    l.push_back("}");
    l.push_back("}");
  }
  l.push_back("}");  // Spine
  for (int side = 0; side < 2; ++side) {
    double x = side == 0 ? 1 : -1;
    std::string n = side == 0 ? "Left" : "Right";
    joint(n + "UpLeg", 10 * x, -5, 0);
    joint(n + "Leg", 0, -45, 0);
    joint(n + "Foot", 0, -42, 0);
    endSite(0, -5, 12);
    l.push_back("}");
    l.push_back("}");
    l.push_back("}");
  }
  l.push_back("}");
  l.push_back("MOTION");
  l.push_back("Frames: 2");
  l.push_back("Frame Time: 0.0333333");
  const int channels = 6 + 3 * 14;
  std::string row = firstRow;
  if (row.empty()) {
    row = Num(3 * s) + " " + Num(97 * s) + " " + Num(4 * s);
    for (int k = 3; k < channels; ++k) row += " 0";
  }
  l.push_back(row);
  std::string second = Num(5 * s) + " " + Num(99 * s) + " " + Num(4 * s);
  for (int k = 3; k < channels; ++k) second += " 0";
  l.push_back(second);
  return Join(l);
}

TEST(BvhIoUnits, DetectedFromTheHipHeight) {
  struct Case {
    double unitsPerMetre;
    const char* units;
  } cases[] = {
      {1.0, "m"}, {100.0, "cm"}, {1000.0, "mm"}, {1.0 / 0.0254, "inch"}, {0.45 / 0.0254, "cmu"}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.units);
    Expected<Asset> a = LoadText(HumanoidBvh(c.unitsPerMetre / 100.0));
    ASSERT_OK(a);
    EXPECT_EQ(a->units, c.units);
    EXPECT_NEAR(a->unitScale, 1.0 / c.unitsPerMetre, 1e-4 / c.unitsPerMetre);
    EXPECT_TRUE(a->warnings.empty()) << a->warnings[0];
    // Everything in metres, standing on the floor: hips 0.97 m, head 1.57 m, T-pose rest.
    std::vector<glm::vec3> p = WorldPositions(a->skeleton, a->skeleton.restLocal);
    EXPECT_NEAR(p[0].y, 0.97f, 1e-4f);
    EXPECT_NEAR(p[a->skeleton.FindJoint("Head")].y, 1.57f, 1e-4f);
    EXPECT_NEAR(p[a->skeleton.FindJoint("LeftHand")].x, 0.71f, 1e-4f);
    // The second frame is 2 cm higher and 2 cm to the side.
    std::vector<glm::vec3> q = WorldPositions(a->skeleton, Sample(*a, a->clips[0].duration));
    EXPECT_NEAR(q[0].y, 0.99f, 1e-4f);
    EXPECT_NEAR(q[0].x - p[0].x, 0.02f, 1e-4f);
  }
}

TEST(BvhIoUnits, RootModeDetectionAndForcing) {
  // OFFSET (3, 97, 4) and frame 0 at the OFFSET: absolute (rltonoli).
  Expected<Asset> absolute = LoadText(HumanoidBvh(1.0, "3 97 4"));
  ASSERT_OK(absolute);
  const Track* t = FindTrack(absolute->clips[0], 0, TrackPath::kTranslation);
  ASSERT_NE(t, nullptr);
  EXPECT_NEAR(t->values[0].x, 0.03f, 1e-6f);
  EXPECT_NEAR(t->values[0].z, 0.04f, 1e-6f);
  // OFFSET (3, 97, 4) and small channels: relative (CC3).
  std::string smallRow = "0.5 1 -0.5";
  for (int k = 3; k < 48; ++k) smallRow += " 0";
  Expected<Asset> relative = LoadText(HumanoidBvh(1.0, "3 97 4", smallRow));
  ASSERT_OK(relative);
  t = FindTrack(relative->clips[0], 0, TrackPath::kTranslation);
  EXPECT_NEAR(t->values[0].x, 0.035f, 1e-6f);
  EXPECT_NEAR(t->values[0].z, 0.035f, 1e-6f);
  // The floor puts the hips at 0.97 m whatever the reading.
  EXPECT_NEAR(t->values[0].y, 0.97f, 1e-5f);
  // Forced absolute on the same file: x = 0.5 cm.
  LoadOptions force;
  force.bvhRootMode = 1;
  Expected<Asset> forced = LoadText(HumanoidBvh(1.0, "3 97 4", smallRow), force);
  ASSERT_OK(forced);
  EXPECT_NEAR(FindTrack(forced->clips[0], 0, TrackPath::kTranslation)->values[0].x, 0.005f, 1e-6f);
  force.bvhRootMode = 3;
  EXPECT_EQ(LoadText(HumanoidBvh(1.0), force).message(),
            "BVH: bvhRootMode must be 0 (detect), 1 (absolute) or 2 (relative)");
}

// One joint, rotation channels in `order`, one frame of `angles` (degrees).
Expected<Asset> SingleJoint(const std::string& channels, const std::string& row) {
  int count = 0;
  for (size_t p = 0; p < channels.size();) {
    size_t q = channels.find(' ', p);
    if (q == std::string::npos) q = channels.size();
    if (q > p) ++count;
    p = q + 1;
  }
  return LoadText(Join({"HIERARCHY", "ROOT Box", "{", "OFFSET 0 0 0",
                        "CHANNELS " + std::to_string(count) + " " + channels, "End Site", "{",
                        "OFFSET 0 1 0", "}", "}", "MOTION", "Frames: 1", "Frame Time: 0.5", row}));
}

TEST(BvhIoEuler, ProductInChannelOrderMatchesHandComputedQuaternions) {
  const float h = std::sqrt(0.5f);
  struct Case {
    const char* channels;
    const char* row;
    glm::quat expected;  // glm (w, x, y, z)
  } cases[] = {
      {"Zrotation Xrotation Yrotation", "90 0 0", glm::quat(h, 0, 0, h)},
      {"Zrotation Xrotation Yrotation", "0 90 0", glm::quat(h, h, 0, 0)},
      {"Zrotation Xrotation Yrotation", "0 0 -90", glm::quat(h, 0, -h, 0)},
      // Rz(90) Rx(90) = (c + s k)(c + s i) = 0.5 (1 + i + j + k).
      {"Zrotation Xrotation Yrotation", "90 90 0", glm::quat(0.5f, 0.5f, 0.5f, 0.5f)},
      // Rx(90) Rz(90) = (c + s i)(c + s k) = 0.5 (1 + i - j + k).
      {"Xrotation Zrotation Yrotation", "90 90 0", glm::quat(0.5f, 0.5f, -0.5f, 0.5f)},
      // Ry(90) Rx(90) = (c + s j)(c + s i) = 0.5 (1 + i + j - k).
      {"Yrotation Xrotation Zrotation", "90 90 0", glm::quat(0.5f, 0.5f, 0.5f, -0.5f)},
      // Rz(180) = k; Ry(90) Rz(180) = (c + s j) k = h (k + i).
      {"Yrotation Zrotation", "90 180", glm::quat(0, h, 0, h)},
      // Positions among the rotations do not change the rotation.
      {"Zrotation Xposition Xrotation Yposition Zposition Yrotation", "90 1 90 2 3 0",
       glm::quat(0.5f, 0.5f, 0.5f, 0.5f)},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.channels) + " : " + c.row);
    LoadOptions o;
    Expected<Asset> a = SingleJoint(c.channels, c.row);
    ASSERT_OK(a);
    const Track* t = FindTrack(a->clips[0], 0, TrackPath::kRotation);
    ASSERT_NE(t, nullptr);
    EXPECT_LT(RotationDistance(TrackQuat(*t, 0), c.expected), 1e-5f);
  }
  // The rotation acts on vectors as Rz * Rx * Ry: Ry first, then Rx, then Rz.
  Expected<Asset> a = SingleJoint("Zrotation Xrotation Yrotation", "90 90 0");
  ASSERT_OK(a);
  glm::vec3 v = TrackQuat(*FindTrack(a->clips[0], 0, TrackPath::kRotation), 0) * glm::vec3(0, 1, 0);
  EXPECT_NEAR(v.x, 0.0f, 1e-6f);
  EXPECT_NEAR(v.y, 0.0f, 1e-6f);
  EXPECT_NEAR(v.z, 1.0f, 1e-6f);
}

TEST(BvhIoChannels, ThreeChannelRootAndSixChannelJoints) {
  // A root with rotations only keeps its OFFSET as a constant translation track; a child with
  // position channels that move keeps them, one whose channels equal the OFFSET drops them.
  std::string text = Join({"HIERARCHY",
                           "ROOT Hips",
                           "{",
                           "OFFSET 0 100 0",
                           "CHANNELS 3 Yrotation Xrotation Zrotation",
                           "JOINT Slider",
                           "{",
                           "OFFSET 0 -50 0",
                           "CHANNELS 6 Zrotation Xrotation Yrotation Xposition Yposition Zposition",
                           "JOINT Fixed",
                           "{",
                           "OFFSET 0 -50 0",
                           "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                           "End Site",
                           "{",
                           "OFFSET 0 0 0",
                           "}",
                           "}",
                           "}",
                           "}",
                           "MOTION",
                           "Frames: 2",
                           "Frame Time: 0.1",
                           "0 0 0  0 0 0 0 -50 0  0 -50 0 0 0 0",
                           "90 0 0  0 0 0 10 -50 0  0 -50 0 0 0 0"});
  LoadOptions o;
  o.bvhUnitScale = 0.01f;
  Expected<Asset> a = LoadText(text, o);
  ASSERT_OK(a);
  const AnimationClip& clip = a->clips[0];
  int slider = a->skeleton.FindJoint("Slider"), fixed = a->skeleton.FindJoint("Fixed");
  const Track* root = FindTrack(clip, 0, TrackPath::kTranslation);
  ASSERT_NE(root, nullptr);
  EXPECT_NEAR(root->values[0].y, 1.0f, 1e-6f);  // the fixed joint's end touches the floor
  EXPECT_EQ(root->values[1], root->values[0]);
  const Track* s = FindTrack(clip, slider, TrackPath::kTranslation);
  ASSERT_NE(s, nullptr);
  EXPECT_NEAR(s->values[1].x, 0.1f, 1e-6f);
  EXPECT_NEAR(s->values[1].y, -0.5f, 1e-6f);
  EXPECT_EQ(FindTrack(clip, fixed, TrackPath::kTranslation), nullptr);
  EXPECT_NE(FindTrack(clip, fixed, TrackPath::kRotation), nullptr);
  const Track* r = FindTrack(clip, 0, TrackPath::kRotation);
  const float h = std::sqrt(0.5f);
  EXPECT_LT(RotationDistance(TrackQuat(*r, 1), glm::quat(h, 0, h, 0)), 1e-5f);
  EXPECT_FLOAT_EQ(clip.frameRate, 10.0f);
  EXPECT_FLOAT_EQ(clip.duration, 0.1f);
}

TEST(BvhIoParser, ToleratesLayoutVariations) {
  const std::string lf = HumanoidBvh(1.0);
  Expected<Asset> reference = LoadText(lf);
  ASSERT_OK(reference);
  std::string crlf, cr, tabs;
  for (char c : lf) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
    tabs += c == ' ' ? std::string(" \t  ") : std::string(1, c);
  }
  for (const std::string* text : {&crlf, &cr, &tabs}) {
    Expected<Asset> a = LoadText("\xEF\xBB\xBF" + *text);
    ASSERT_OK(a);
    ASSERT_EQ(a->skeleton.names, reference->skeleton.names);
    for (int j = 0; j < a->skeleton.jointCount(); ++j)
      EXPECT_EQ(a->skeleton.restLocal[j].translation, reference->skeleton.restLocal[j].translation);
  }
  // Glued labels, names with spaces, braces on the name line, keywords in any case.
  Expected<Asset> b =
      LoadText(Join({"hierarchy", "ROOT My Hips {", "OFFSET 0 0 0",
                     "channels 3 zrotation xrotation yrotation", "End Site {", "OFFSET 0 -1 0 } }",
                     "MOTION", "Frames:2", "Frame Time:.5", "1e1 -0 +2.5", "0 0 0"}));
  ASSERT_OK(b);
  EXPECT_EQ(b->skeleton.names[0], "My Hips");
  EXPECT_EQ(b->skeleton.names[1], "My Hips_end");
  EXPECT_EQ(b->clips[0].frameCount(), 2);
  EXPECT_FLOAT_EQ(b->clips[0].frameRate, 2.0f);
  // Frame rates close to an integer are rounded (1 / 0.016667 = 59.9988).
  Expected<Asset> c =
      LoadText(Join({"HIERARCHY", "ROOT A", "{", "OFFSET 0 0 0", "CHANNELS 1 Zrotation", "}",
                     "MOTION", "Frames: 1", "Frame Time: 0.016667", "0"}));
  ASSERT_OK(c);
  EXPECT_FLOAT_EQ(c->clips[0].frameRate, 60.0f);
  EXPECT_EQ(c->clips[0].name, "bvh");
}

// ---------------------------------------------------------------------------------------------
// Malformed input: each error names the line and what is wrong.

std::vector<std::string> BaseLines() {
  return {
      "HIERARCHY",                                                                 // 1
      "ROOT Hips",                                                                 // 2
      "{",                                                                         // 3
      "  OFFSET 0 0 0",                                                            // 4
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",  // 5
      "  JOINT Chest",                                                             // 6
      "  {",                                                                       // 7
      "    OFFSET 0 10 0",                                                         // 8
      "    CHANNELS 3 Zrotation Xrotation Yrotation",                              // 9
      "    End Site",                                                              // 10
      "    {",                                                                     // 11
      "      OFFSET 0 5 0",                                                        // 12
      "    }",                                                                     // 13
      "  }",                                                                       // 14
      "}",                                                                         // 15
      "MOTION",                                                                    // 16
      "Frames: 2",                                                                 // 17
      "Frame Time: 0.04",                                                          // 18
      "0 90 0 0 0 0 0 0 0",                                                        // 19
      "1 90 0 0 0 0 10 0 0",                                                       // 20
  };
}

std::string Edited(int line, const std::string& replacement) {
  std::vector<std::string> l = BaseLines();
  l[line - 1] = replacement;
  return Join(l);
}
std::string Truncated(int lines) {
  std::vector<std::string> l = BaseLines();
  l.resize(lines);
  return Join(l);
}
std::string Without(int line) {
  std::vector<std::string> l = BaseLines();
  l.erase(l.begin() + (line - 1));
  return Join(l);
}

TEST(BvhIoErrors, BaseFileIsValid) {
  Expected<Asset> a = LoadText(Join(BaseLines()));
  ASSERT_OK(a);
  EXPECT_EQ(a->skeleton.jointCount(), 3);
  EXPECT_EQ(a->clips[0].frameCount(), 2);
  EXPECT_FLOAT_EQ(a->clips[0].frameRate, 25.0f);
}

TEST(BvhIoErrors, ExactMessages) {
  struct Case {
    std::string text;
    std::string message;
  } cases[] = {
      {"", "BVH line 1: empty file, expected HIERARCHY"},
      {"{ HIERARCHY", "BVH line 1: expected HIERARCHY at the start of a BVH file, got '{'"},
      {Truncated(9), "BVH line 9: unexpected end of file: 'Chest' opened at line 6 is not closed"},
      {Truncated(15), "BVH line 15: unexpected end of file, expected MOTION"},
      {Truncated(17), "BVH line 17: expected 'Frame Time:', got end of file"},
      {Truncated(19), "BVH line 19: the file ends after 1 of the 2 frame rows of 'Frames: 2'"},
      {Without(9), "BVH line 9: joint 'Chest' (line 6) has no CHANNELS before its End Site"},
      {Edited(9, "CHANNELS 3 Zrotation Xrotation"),
       "BVH line 10: CHANNELS 3 of 'Chest': channel 3 is 'End', not one of Xposition..Zrotation"},
      {Edited(9, "CHANNELS 3 Zrotation Zrotation Yrotation"),
       "BVH line 9: channel Zrotation twice in 'Chest'"},
      {Edited(9, "CHANNELS 7 Zrotation Xrotation Yrotation"),
       "BVH line 9: CHANNELS 7 in 'Chest': at most 6 channels per joint"},
      {Edited(9, "CHANNELS three Zrotation Xrotation Yrotation"),
       "BVH line 9: expected the channel count (a non-negative integer), got 'three'"},
      {Edited(5, ""), "BVH line 6: joint 'Hips' (line 2) has no CHANNELS before its child joints"},
      {Edited(8, "OFFSET 0 1x 0"), "BVH line 8: expected an OFFSET value, got '1x'"},
      {Edited(8, "OFFSET 0 inf 0"), "BVH line 8: an OFFSET value 'inf' is not a finite number"},
      {Without(8), "BVH line 13: 'Chest' (line 6) has no OFFSET"},
      {Edited(20, "1 90 0 0 0 0 10 0"),
       "BVH line 20: frame 1 has 8 values, the CHANNELS declare 9"},
      {Edited(20, "1 90 0 0 0 0 10 0 0 0"),
       "BVH line 20: frame 1 has 10 values, the CHANNELS declare 9"},
      {Edited(17, "Frames: 3"),
       "BVH line 20: the file ends after 2 of the 3 frame rows of 'Frames: 3'"},
      {Edited(17, "Frames: 1"), "BVH line 20: more frame rows than 'Frames: 1'"},
      {Truncated(16) + "Frames: 1000000\nFrame Time: 0.01\n",
       "BVH line 18: the file ends after 0 of the 1000000 frame rows of 'Frames: 1000000'"},
      {Edited(17, "Frames: 1000001"),
       "BVH line 17: Frames: 1000001 exceeds the limit of 1000000 frames (LoadLimits::maxFrames)"},
      {Edited(17, "Frames: -2"),
       "BVH line 17: expected the frame count (a non-negative integer), got '-2'"},
      {Edited(17, "Frame: 2"), "BVH line 17: expected 'Frames:', got 'Frame:'"},
      {Edited(19, "0 nan 0 0 0 0 0 0 0"),
       "BVH line 19: frame 0: value 'nan' is not a finite number"},
      {Edited(19, "0 1.#INF 0 0 0 0 0 0 0"),
       "BVH line 19: frame 0: value '1.#INF' is not a finite number"},
      {Edited(19, "0 -nan(ind) 0 0 0 0 0 0 0"),
       "BVH line 19: frame 0: value '-nan(ind)' is not a finite number"},
      {Edited(19, "0 1e999 0 0 0 0 0 0 0"),
       "BVH line 19: frame 0: value '1e999' is not a finite number"},
      {Edited(20, "1 90 0 0 0 0 1O 0 0"), "BVH line 20: frame 1: '1O' is not a number"},
      {Edited(18, "Frame Time: 0"), "BVH line 18: Frame Time must be positive, got 0"},
      {Edited(18, "Frame Time: -0.04"), "BVH line 18: Frame Time must be positive, got -0.04"},
      {Edited(18, "Frame Time: fast"), "BVH line 18: expected the Frame Time, got 'fast'"},
      {Edited(18, "Frame Time: NaN"), "BVH line 18: the Frame Time 'NaN' is not a finite number"},
      {Edited(15, "}\n}"), "BVH line 16: '}' without a matching '{'"},
      {Without(14), "BVH line 15: MOTION before the closing '}' of 'Hips' opened at line 2"},
      {Edited(7, ""), "BVH line 8: expected '{' after JOINT Chest, got 'OFFSET'"},
      {Edited(6, "JOINT"), "BVH line 6: JOINT without a name"},
      {Edited(10, "End Zone"), "BVH line 10: expected 'End Site', got 'End' 'Zone'"},
      {Edited(12, "CHANNELS 1 Zrotation"), "BVH line 12: CHANNELS in an End Site"},
      {Edited(12, "OFFSET 0 5 0 JOINT X {"), "BVH line 12: JOINT inside an End Site"},
      {Edited(2, "JOINT Hips"), "BVH line 2: JOINT outside a ROOT block"},
      {Edited(6, "ROOT Chest"), "BVH line 6: ROOT inside joint 'Hips'"},
      {Edited(9, "CHANNELS 3 Zrotation Xrotation Yrotation OFFSET 0 0 0"),
       "BVH line 9: second OFFSET in 'Chest'"},
      {Edited(16, "MOTIONS"), "BVH line 16: unexpected 'MOTIONS' in HIERARCHY"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    Expected<Asset> a = LoadText(c.text);
    ASSERT_FALSE(a.ok());
    EXPECT_EQ(a.message(), c.message);
  }
  LoadOptions named;
  named.name = "take.bvh";
  EXPECT_EQ(LoadText(Edited(8, "OFFSET 0 1x 0"), named).message(),
            "take.bvh line 8: expected an OFFSET value, got '1x'");
}

TEST(BvhIoErrors, LimitsAndNesting) {
  LoadOptions small;
  small.limits.maxJoints = 2;
  EXPECT_EQ(LoadText(Join(BaseLines()), small).message(),
            "BVH line 10: more than 2 joints (LoadLimits::maxJoints)");
  small = LoadOptions();
  small.limits.maxFrames = 1;
  EXPECT_EQ(LoadText(Join(BaseLines()), small).message(),
            "BVH line 17: Frames: 2 exceeds the limit of 1 frames (LoadLimits::maxFrames)");
  small = LoadOptions();
  small.limits.maxBytes = 100;
  const std::string base = Join(BaseLines());
  EXPECT_EQ(LoadText(base, small).message(),
            "BVH: " + std::to_string(base.size()) +
                " bytes exceed the limit of 100 (LoadLimits::maxBytes)");

  // 300 nested joints: refused at the limit, without recursion.
  std::string deep =
      "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 1; i < 300; ++i)
    deep += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n";
  Expected<Asset> a = LoadText(deep);
  ASSERT_FALSE(a.ok());
  // Joint J256 is the 257th open block; each joint takes 4 lines after the root's 5.
  EXPECT_EQ(a.message(), "BVH line " + std::to_string(5 + 255 * 4 + 1) +
                             ": joints nested deeper than 256 levels");
  // 200 levels are fine.
  std::string ok =
      "HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n";
  for (int i = 1; i < 200; ++i)
    ok += "JOINT J" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n";
  for (int i = 0; i < 200; ++i) ok += "}\n";
  ok += "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0";
  for (int i = 1; i < 200; ++i) ok += " 5";
  Expected<Asset> b = LoadText(ok + "\n");
  ASSERT_OK(b);
  EXPECT_EQ(b->skeleton.jointCount(), 200);
}

// ---------------------------------------------------------------------------------------------
// Writer.

// Compares the sampled local transforms of two assets at every frame of the first, by name:
// rotations within 1e-4 rad, translations and world positions within 1e-5 m.
void ExpectSameMotion(const Asset& original, const Asset& back) {
  const Skeleton& a = original.skeleton;
  const Skeleton& b = back.skeleton;
  const AnimationClip& clipA = original.clips[0];
  const AnimationClip& clipB = back.clips[0];
  ASSERT_EQ(clipB.frameCount(), clipA.frameCount());
  EXPECT_NEAR(clipB.frameRate, clipA.frameRate, 1e-4f * clipA.frameRate);
  std::vector<int> map(a.jointCount(), -1);
  for (int j = 0; j < a.jointCount(); ++j) {
    map[j] = b.FindJoint(a.names[j]);
    ASSERT_GE(map[j], 0) << a.names[j];
  }
  float worstAngle = 0.0f, worstTranslation = 0.0f, worstWorld = 0.0f;
  for (int f = 0; f < clipA.frameCount(); ++f) {
    const float time = std::min(f / clipA.frameRate, clipA.duration);
    std::vector<Transform> la = Sample(original, time), lb = Sample(back, time);
    std::vector<glm::vec3> wa = WorldPositions(a, la), wb = WorldPositions(b, lb);
    for (int j = 0; j < a.jointCount(); ++j) {
      const int k = map[j];
      if (!IsEndSite(a, j))
        worstAngle = std::max(worstAngle, RotationDistance(la[j].rotation, lb[k].rotation));
      worstTranslation =
          std::max(worstTranslation, glm::length(la[j].translation - lb[k].translation));
      worstWorld = std::max(worstWorld, glm::length(wa[j] - wb[k]));
    }
  }
  EXPECT_LT(worstAngle, 1e-4f);
  EXPECT_LT(worstTranslation, 1e-5f);
  EXPECT_LT(worstWorld, 1e-5f);
}

LoadOptions ReadBackOptions(float unitScale, BvhRestPose rest = BvhRestPose::kFirstFrame) {
  LoadOptions o;
  o.bvhUnitScale = unitScale;
  o.bvhRestPose = rest;
  return o;
}

TEST(BvhIoWriter, FormatOfTheOutput) {
  Expected<Asset> a = LoadText(HumanoidBvh(1.0));
  ASSERT_OK(a);
  Expected<std::string> text = WriteBvh(a->skeleton, a->clips[0], 0.01f);
  ASSERT_OK(text);
  const std::string& t = *text;
  EXPECT_EQ(
      t.rfind(
          "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n"
          "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
          "\tJOINT Spine\n\t{\n\t\tOFFSET 0 10 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n",
          0),
      0u);
  // Head_end is written back as the End Site it came from.
  EXPECT_NE(t.find("\t\tJOINT Head\n\t\t{\n\t\t\tOFFSET 0 50 0\n"
                   "\t\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
                   "\t\t\tEnd Site\n\t\t\t{\n\t\t\t\tOFFSET 0 15 0\n\t\t\t}\n\t\t}\n"),
            std::string::npos);
  EXPECT_EQ(t.find("JOINT Head_end"), std::string::npos);
  EXPECT_NE(t.find("MOTION\nFrames: 2\nFrame Time: 0.0333333"), std::string::npos);
  // Frame 0: root at (3, 97, 4) cm, everything else zero.
  EXPECT_NE(t.find("\n3 97 4 0 0 0 0 0 0"), std::string::npos) << t.substr(t.find("MOTION"));

  // A leaf that is not an End Site gets a zero-length one; names lose their spaces.
  Skeleton s;
  s.names = {"root bone", "tip"};
  s.parents = {-1, 0};
  s.restLocal.resize(2);
  s.restLocal[1].translation = glm::vec3(0, 0.5f, 0);
  s.sourceIndex = {0, 1};
  AnimationClip clip;
  clip.frameRate = 10.0f;
  Expected<std::string> two = WriteBvh(s, clip, 1.0f);
  ASSERT_OK(two);
  EXPECT_EQ(*two,
            "HIERARCHY\nROOT root_bone\n{\n\tOFFSET 0 0 0\n"
            "\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
            "\tJOINT tip\n\t{\n\t\tOFFSET 0 0.5 0\n\t\tCHANNELS 3 Zrotation Xrotation Yrotation\n"
            "\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 0 0\n\t\t}\n\t}\n}\n"
            "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0 0 0 0 0 0\n");
  EXPECT_EQ(WriteBvh(s, clip, 0.0f).message(),
            "WriteBvh: unitScale must be a positive number of metres per unit");
  clip.frameRate = 0.0f;
  EXPECT_EQ(WriteBvh(s, clip, 1.0f).message(), "WriteBvh: clip '' has no positive frame rate");
}

TEST(BvhIoWriter, RoundTripOfTheSharedFiles) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* path :
       {"motions/rltonoli_source_animation-entender.bvh",
        "motions/cmu_05_03_folding_arms_iclone-ccrig.bvh", "motions/cmu_01_01_cgspeed_assimp.bvh",
        "characters/rltonoli_target_skeleton.bvh"}) {
    SCOPED_TRACE(path);
    Expected<Asset> original = LoadBvh(test::ReadBytes(test::SharedData(path)));
    ASSERT_OK(original);
    // The tracks hold absolute local rotations, so any rest option gives the same motion.
    for (BvhRestPose rest : {BvhRestPose::kFirstFrame, BvhRestPose::kZeroRotation}) {
      const float unitScale = rest == BvhRestPose::kFirstFrame ? 0.01f : 1.0f;
      Expected<std::string> text = WriteBvh(original->skeleton, original->clips[0], unitScale);
      ASSERT_OK(text);
      Expected<Asset> back = LoadText(*text, ReadBackOptions(unitScale, rest));
      ASSERT_OK(back);
      ExpectSameMotion(*original, *back);
    }
  }
}

TEST(BvhIoWriter, RoundTripWithDefaultOptionsDetectsTheSameConventions) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Expected<Asset> original =
      LoadBvh(test::ReadBytes(test::SharedData("motions/rltonoli_source_animation-boca.bvh")));
  ASSERT_OK(original);
  Expected<std::string> text = WriteBvh(original->skeleton, original->clips[0], 0.01f);
  ASSERT_OK(text);
  Expected<Asset> back = LoadText(*text);
  ASSERT_OK(back);
  EXPECT_EQ(back->units, "cm");
  ExpectSameMotion(*original, *back);
  // The rest is frame 0 again (a T-pose), the zero pose of the written file being degenerate.
  for (int j = 0; j < original->skeleton.jointCount(); ++j) {
    int k = back->skeleton.FindJoint(original->skeleton.names[j]);
    EXPECT_LT(RotationDistance(original->skeleton.restLocal[j].rotation,
                               back->skeleton.restLocal[k].rotation),
              1e-4f);
  }
}

TEST(BvhIoWriter, GimbalLockRotationsRoundTrip) {
  // Local rotations with the middle (X) angle at +-90 degrees, where Z and Y are coupled.
  Skeleton s;
  s.names = {"Hips", "A", "A_end"};
  s.parents = {-1, 0, 1};
  s.restLocal.resize(3);
  s.restLocal[1].translation = glm::vec3(0, -0.5f, 0);
  s.restLocal[2].translation = glm::vec3(0, -0.5f, 0);
  s.sourceIndex = {0, 1, 2};
  AnimationClip clip;
  clip.frameRate = 10.0f;
  Track root, a;
  root.joint = 0;
  root.path = TrackPath::kTranslation;
  a.joint = 1;
  a.path = TrackPath::kRotation;
  const float lockAngles[] = {90.0f, -90.0f, 89.999f, -89.9999f, 90.0f, 0.0f};
  int key = 0;
  for (float x : lockAngles) {
    for (float z : {0.0f, 37.0f, -120.0f}) {
      glm::quat q = glm::angleAxis(glm::radians(z), glm::vec3(0, 0, 1)) *
                    glm::angleAxis(glm::radians(x), glm::vec3(1, 0, 0)) *
                    glm::angleAxis(glm::radians(25.0f), glm::vec3(0, 1, 0));
      a.times.push_back(key / 10.0f);
      a.values.push_back(glm::vec4(q.x, q.y, q.z, q.w));
      root.times.push_back(key / 10.0f);
      root.values.push_back(glm::vec4(0, 2.0f, 0, 0));  // high enough that the floor is below
      ++key;
    }
  }
  clip.tracks = {root, a};
  clip.duration = (key - 1) / 10.0f;
  Asset original;
  original.skeleton = s;
  original.clips = {clip};
  Expected<std::string> text = WriteBvh(s, clip, 0.01f);
  ASSERT_OK(text);
  LoadOptions o = ReadBackOptions(0.01f);
  Expected<Asset> back = LoadText(*text, o);
  ASSERT_OK(back);
  // The loader stands frame 0 on the floor; move the original the same way before comparing.
  const float lowest = LowestY(WorldPositions(s, Sample(original, 0.0f)));
  for (glm::vec4& v : original.clips[0].tracks[0].values) v.y -= lowest;
  ExpectSameMotion(original, *back);
}

// Random skeletons and channel orders: load -> write -> load gives the same motion.
TEST(BvhIoWriter, RandomSkeletonsAndChannelOrdersRoundTrip) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> offset(-20.0, 20.0), angle(-180.0, 180.0);
  const char* axes[] = {"Xrotation", "Yrotation", "Zrotation"};
  const char* positions[] = {"Xposition", "Yposition", "Zposition"};
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const int joints = 2 + static_cast<int>(rng() % 15);
    std::vector<int> parent(joints, -1), channelCount(joints);
    std::vector<std::vector<std::string>> channels(joints);
    for (int j = 1; j < joints; ++j) parent[j] = static_cast<int>(rng() % j);
    for (int j = 0; j < joints; ++j) {
      std::vector<std::string> c = {axes[0], axes[1], axes[2]};
      std::shuffle(c.begin(), c.end(), rng);
      if (j == 0 || rng() % 4 == 0) {  // position channels at a random place
        for (const char* p : positions) c.insert(c.begin() + rng() % (c.size() + 1), p);
      }
      channels[j] = c;
    }
    // Children lists and a depth-first text (parents before children in file order).
    std::vector<std::vector<int>> children(joints);
    for (int j = 1; j < joints; ++j) children[parent[j]].push_back(j);
    std::string text = "HIERARCHY\n";
    std::vector<int> fileOrder;
    std::vector<std::pair<int, size_t>> stack = {{0, 0}};
    auto open = [&](int j) {
      text += (j == 0 ? "ROOT J" : "JOINT J") + std::to_string(j) + "\n{\nOFFSET ";
      text += Num(j == 0 ? 0.0 : offset(rng)) + " " + Num(offset(rng)) + " " + Num(offset(rng));
      text += "\nCHANNELS " + std::to_string(channels[j].size());
      for (const std::string& c : channels[j]) text += " " + c;
      text += "\n";
      fileOrder.push_back(j);
    };
    open(0);
    while (!stack.empty()) {
      auto& [j, next] = stack.back();
      if (next < children[j].size()) {
        int c = children[j][next++];
        open(c);
        stack.push_back({c, 0});
        continue;
      }
      if (children[j].empty()) text += "End Site\n{\nOFFSET 0 3 0\n}\n";
      text += "}\n";
      stack.pop_back();
    }
    const int frames = 5;
    text += "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.02\n";
    for (int f = 0; f < frames; ++f) {
      for (int j : fileOrder)
        for (const std::string& c : channels[j]) {
          double v = c[1] == 'p' ? offset(rng) : angle(rng);
          if (f == 1 && c == "Xrotation") v = 90.0;  // gimbal lock in ZXY for the writer
          text += Num(v) + " ";
        }
      text += "\n";
    }
    Expected<Asset> original = LoadText(text);
    ASSERT_OK(original);
    Expected<std::string> written = WriteBvh(original->skeleton, original->clips[0], 0.01f);
    ASSERT_OK(written);
    Expected<Asset> back = LoadText(*written, ReadBackOptions(0.01f));
    ASSERT_OK(back);
    ExpectSameMotion(*original, *back);
  }
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Random byte edits and truncations of valid files never crash: each load either succeeds with
// a valid skeleton and finite tracks, or fails with a located message.
TEST(BvhIoErrors, MutatedFilesFailCleanly) {
  std::mt19937 rng(777);
  const std::string sources[] = {Join(BaseLines()), HumanoidBvh(1.0)};
  const char alphabet[] = "0123456789.-+eE{}\n\r\t :#naifNSJROTCHxyzXYZ";
  int failures = 0, successes = 0;
  for (int trial = 0; trial < 600; ++trial) {
    std::string text = sources[trial % 2];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int e = 0; e < edits && !text.empty(); ++e) {
      size_t at = rng() % text.size();
      switch (rng() % 4) {
        case 0:
          text[at] = alphabet[rng() % (sizeof alphabet - 1)];
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        case 2:
          text.insert(at, 1, alphabet[rng() % (sizeof alphabet - 1)]);
          break;
        default:
          text.resize(at);
          break;
      }
    }
    Expected<Asset> a = LoadText(text);
    if (!a.ok()) {
      ++failures;
      EXPECT_EQ(a.message().rfind("BVH line ", 0), 0u) << a.message();
      continue;
    }
    ++successes;
    EXPECT_OK(a->skeleton.Validate());
    for (const Track& t : a->clips[0].tracks)
      for (const glm::vec4& v : t.values)
        EXPECT_TRUE(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
                    std::isfinite(v.w));
  }
  // Both outcomes occur (edits inside numbers often keep the file valid).
  EXPECT_GT(failures, 100);
  EXPECT_GT(successes, 10);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

std::string WithEndOffset(const std::string& y) {
  return Join({"HIERARCHY", "ROOT A", "{", "OFFSET 0 0 0", "CHANNELS 1 Zrotation", "End Site", "{",
               "OFFSET 0 " + y + " 0", "}", "End Site", "{", "OFFSET 0 0 0", "}", "}", "MOTION",
               "Frames: 1", "Frame Time: 0.1", "0"});
}

TEST(BvhIoParser, NumberSpellings) {
  struct Case {
    const char* text;
    float value;
  } cases[] = {{"0.1234567890123456789012345", 0.12345679f},
               {"1.5E+2", 150.0f},
               {"-.5e-1", -0.05f},
               {"+00012.50", 12.5f},
               {"5.", 5.0f},
               {"8.88178e-016", 8.88178e-16f},
               {"1e-999", 0.0f},
               {"12345678901234567890123", 1.2345679e22f},
               {"0.000000000000000000000000000000000000000000000000000000000000000001e66", 1.0f}};
  LoadOptions o;
  o.bvhUnitScale = 1.0f;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    Expected<Asset> a = LoadText(WithEndOffset(c.text), o);
    ASSERT_OK(a);
    ASSERT_EQ(a->skeleton.names[1], "A_end");
    EXPECT_EQ(a->skeleton.names[2], "A_end2");  // a second End Site of the same joint
    EXPECT_FLOAT_EQ(a->skeleton.restLocal[1].translation.y, c.value);
  }
  struct Bad {
    const char* text;
    const char* message;
  } bad[] = {{"1e400", "BVH line 8: an OFFSET value '1e400' is not a finite number"},
             {"1e", "BVH line 8: expected an OFFSET value, got '1e'"},
             {".", "BVH line 8: expected an OFFSET value, got '.'"},
             {"--1", "BVH line 8: expected an OFFSET value, got '--1'"},
             {"1.2.3", "BVH line 8: expected an OFFSET value, got '1.2.3'"},
             {"0x10", "BVH line 8: expected an OFFSET value, got '0x10'"},
             {"Infinity", "BVH line 8: an OFFSET value 'Infinity' is not a finite number"}};
  for (const Bad& b : bad) EXPECT_EQ(LoadText(WithEndOffset(b.text)).message(), b.message);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

TEST(BvhIoParser, ZeroFramesAndSeveralRoots) {
  // A skeleton-only file: no tracks, the rest is the zero pose standing on the floor.
  std::string text = HumanoidBvh(1.0);
  text = text.substr(0, text.find("MOTION")) + "MOTION\nFrames: 0\nFrame Time: 0.04\n";
  Expected<Asset> a = LoadText(text);
  ASSERT_OK(a);
  EXPECT_TRUE(a->clips[0].tracks.empty());
  EXPECT_EQ(a->clips[0].frameCount(), 1);
  EXPECT_EQ(a->units, "cm");
  std::vector<glm::vec3> p = WorldPositions(a->skeleton, Sample(*a, 0.0f));
  EXPECT_NEAR(LowestY(p), 0.0f, 1e-6f);
  EXPECT_NEAR(p[0].y, 0.97f, 1e-5f);

  // Two ROOT blocks: two roots, one translation track each, one floor for both.
  Expected<Asset> b = LoadText(Join({"HIERARCHY",
                                     "ROOT A",
                                     "{",
                                     "OFFSET 0 0 0",
                                     "CHANNELS 3 Xposition Yposition Zposition",
                                     "End Site",
                                     "{",
                                     "OFFSET 0 -10 0",
                                     "}",
                                     "}",
                                     "ROOT B",
                                     "{",
                                     "OFFSET 0 0 0",
                                     "CHANNELS 3 Xposition Yposition Zposition",
                                     "End Site",
                                     "{",
                                     "OFFSET 0 -10 0",
                                     "}",
                                     "}",
                                     "MOTION",
                                     "Frames: 1",
                                     "Frame Time: 0.1",
                                     "0 50 0 100 80 0"}));
  ASSERT_OK(b);
  ASSERT_EQ(b->skeleton.jointCount(), 4);
  EXPECT_EQ(b->skeleton.parents[2], -1);
  std::vector<glm::vec3> q = WorldPositions(b->skeleton, Sample(*b, 0.0f));
  const float s = b->unitScale;
  EXPECT_NEAR(q[1].y, 0.0f, 1e-6f);             // A's end is the lowest joint
  EXPECT_NEAR(q[2].y - q[0].y, 30 * s, 1e-6f);  // B keeps its height above A
  EXPECT_NEAR(q[2].x, 100 * s, 1e-6f);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// A steady spin about Z and a tumble through X = 90 degrees: the written angles follow the
// motion without 360-degree jumps, and still read back as the same rotations.
TEST(BvhIoWriter, EulerCurvesStayContinuous) {
  Skeleton s;
  s.names = {"Hips", "Hips_end"};
  s.parents = {-1, 0};
  s.restLocal.resize(2);
  s.restLocal[1].translation = glm::vec3(0, -1.0f, 0);
  s.sourceIndex = {0, 1};
  AnimationClip clip;
  clip.frameRate = 10.0f;
  Track root;
  root.joint = 0;
  root.path = TrackPath::kRotation;
  const int keys = 40;
  for (int k = 0; k < keys; ++k) {
    glm::quat q = glm::angleAxis(glm::radians(20.0f * k), glm::vec3(0, 0, 1)) *
                  glm::angleAxis(glm::radians(5.0f * k), glm::vec3(1, 0, 0));
    root.times.push_back(k / 10.0f);
    root.values.push_back(glm::vec4(q.x, q.y, q.z, q.w));
  }
  clip.tracks = {root};
  clip.duration = (keys - 1) / 10.0f;
  Expected<std::string> text = WriteBvh(s, clip, 0.01f);
  ASSERT_OK(text);
  std::vector<std::string> rows;
  size_t at = text->find("Frame Time:");
  at = text->find('\n', at) + 1;
  while (at < text->size()) {
    size_t end = text->find('\n', at);
    rows.push_back(text->substr(at, end - at));
    at = end + 1;
  }
  ASSERT_EQ(static_cast<int>(rows.size()), keys);
  double previous[3] = {0, 0, 0};
  for (int r = 0; r < keys; ++r) {
    double v[6];
    ASSERT_EQ(std::sscanf(rows[r].c_str(), "%lf %lf %lf %lf %lf %lf", &v[0], &v[1], &v[2], &v[3],
                          &v[4], &v[5]),
              6);
    for (int k = 0; k < 3; ++k) {
      if (r > 0) {
        EXPECT_LT(std::fabs(v[3 + k] - previous[k]), 30.0) << "row " << r;
      }
      previous[k] = v[3 + k];
    }
  }
  EXPECT_GT(previous[0], 500.0);  // Z went on turning past 180 degrees instead of wrapping
  Expected<Asset> back = LoadText(*text, ReadBackOptions(0.01f));
  ASSERT_OK(back);
  const Track* t = FindTrack(back->clips[0], 0, TrackPath::kRotation);
  ASSERT_NE(t, nullptr);
  for (int k = 0; k < keys; ++k) {
    const glm::vec4& v = root.values[k];
    EXPECT_LT(RotationDistance(TrackQuat(*t, k), QuatFromXyzw(v.x, v.y, v.z, v.w)), 1e-4f);
  }
}

}  // namespace
}  // namespace egomap
