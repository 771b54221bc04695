// Invariants of the full egocentric retargeter (the default options: egocentric mode, planes on,
// 2 passes, surface gap on) on whole clips (METHOD.md section 8; docs/evaluation.md
// "Invariants on whole clips"):
// - identity: source = target gives the source motion back;
// - uniform scale: a target that is the source scaled by s gives the source motion scaled by s;
// - facing: a target turned about +Y gives the source motion turned;
// - mirror: retargeting the mirror image of a clip gives the mirror image of the retargeted clip,
//   on left/right symmetric characters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

const char* const kShippedMotions[] = {"arms_crossed",         "clapping",
                                       "foot_touching_knee",   "hand_on_opposite_shoulder",
                                       "hand_over_mouth",      "hands_on_belly",
                                       "hands_on_head",        "hands_on_hips",
                                       "scratch_back_of_head", "sitting_hands_on_knees"};
// The shipped motions whose left and right sides do different things.
const char* const kAsymmetricMotions[] = {"hand_over_mouth", "hand_on_opposite_shoulder",
                                          "arms_crossed", "foot_touching_knee",
                                          "scratch_back_of_head"};
// Right hand to the mouth, the left hand at the thigh (SOURCES.md): a real asymmetric clip.
const char* const kMocapMotion = "motions/rltonoli_source_animation-boca.bvh";

using test::LoadFile;

Asset LoadShippedMotion(const std::string& name) {
  return LoadFile(test::SourcePath("assets/motions/" + name + ".glb"));
}

Character Build(const Asset& asset, bool fitTrunkFaces = CharacterOptions{}.fitTrunkFaces) {
  CharacterOptions options;
  options.fitTrunkFaces = fitTrunkFaces;
  auto c = BuildCharacter(asset, options);
  EXPECT_TRUE(c.ok()) << c.message();
  return c.ok() ? *c : Character();
}

// World matrices of every target joint, frame by frame, for the frames of `clip` at its rate.
std::vector<std::vector<glm::mat4>> RetargetWorld(const Character& source,
                                                  const AnimationClip& clip,
                                                  const Character& target,
                                                  std::vector<std::vector<glm::mat4>>* sourceWorld,
                                                  const RetargetOptions& options = {}) {
  auto r = Retargeter::Create(source, target, options);
  EXPECT_TRUE(r.ok()) << r.message();
  std::vector<std::vector<glm::mat4>> out;
  if (!r.ok()) return out;
  std::vector<Transform> sourceLocal(source.skeleton.jointCount());
  std::vector<Transform> targetLocal(target.skeleton.jointCount());
  std::vector<glm::mat4> targetGlobal(target.skeleton.jointCount());
  std::vector<glm::mat4> sourceGlobal(source.skeleton.jointCount());
  for (int f = 0; f < clip.frameCount(); ++f) {
    EXPECT_OK(SampleClip(source.skeleton, clip, f / clip.frameRate, sourceLocal));
    Status st = (*r)->Retarget(sourceLocal, targetLocal);
    EXPECT_TRUE(st.ok()) << "frame " << f << ": " << st.message();
    EXPECT_OK(ComputeGlobalMatrices(target.skeleton, targetLocal, targetGlobal));
    out.push_back(targetGlobal);
    if (sourceWorld) {
      EXPECT_OK(ComputeGlobalMatrices(source.skeleton, sourceLocal, sourceGlobal));
      sourceWorld->push_back(sourceGlobal);
    }
  }
  return out;
}

// Tolerances (docs/evaluation.md "Invariants on whole clips"): worst joint over every frame;
// rotations are world rotations of every joint, positions every joint's world position.
constexpr float kIdentityRotationTolerance = 1e-4f;  // radians; measured 8.9e-6
constexpr float kIdentityPositionTolerance = 1e-5f;  // metres; measured 3.7e-6
constexpr float kScaleRotationTolerance = 1e-4f;     // measured 4.5e-5 (s = 0.6)
constexpr float kScalePositionTolerance = 2e-5f;     // measured 1.2e-5 (s = 1.7)
// Mirror, characters with the calibration symmetrized: measured 6.7e-5 m, 3.9e-4 rad (the second
// pass's IK near full extension; one pass gives at most 5e-6 m). Shipped calibration: 3.3e-4
// m, 8.3e-4 rad (boca onto the woman), its ~0.1 mm asymmetry amplified by the surface-gap
// denormalisation (1.03 mm, 2.6e-3 rad before contact anchoring and half-step passes).
constexpr float kMirrorPositionTolerance = 1e-4f;
constexpr float kMirrorRotationTolerance = 5e-4f;
constexpr float kShippedMirrorPositionTolerance = 6e-4f;
constexpr float kShippedMirrorRotationTolerance = 1.5e-3f;

// ---------------------------------------------------------------------------------------------
// Identity: source = target (METHOD.md section 8).

struct Deviation {
  float rotation = 0.0f;  // radians, worst over joints and frames
  float position = 0.0f;  // metres
  int rotationJoint = -1, rotationFrame = -1;
  int positionJoint = -1, positionFrame = -1;
};

Deviation CompareWorld(const std::vector<std::vector<glm::mat4>>& expected,
                       const std::vector<std::vector<glm::mat4>>& got, float scale) {
  Deviation d;
  EXPECT_EQ(expected.size(), got.size());
  for (size_t f = 0; f < std::min(expected.size(), got.size()); ++f) {
    for (size_t j = 0; j < expected[f].size(); ++j) {
      const float rotation =
          AngleOf(glm::inverse(RotationOf(expected[f][j])) * RotationOf(got[f][j]));
      const float position =
          glm::length(scale * PositionOf(expected[f][j]) - PositionOf(got[f][j]));
      if (rotation > d.rotation) {
        d.rotation = rotation;
        d.rotationJoint = static_cast<int>(j);
        d.rotationFrame = static_cast<int>(f);
      }
      if (position > d.position) {
        d.position = position;
        d.positionJoint = static_cast<int>(j);
        d.positionFrame = static_cast<int>(f);
      }
    }
  }
  return d;
}

void Print(const char* what, const char* motion, size_t frames, const Character& c,
           const Deviation& d) {
  auto name = [&](int j) { return j < 0 ? "-" : c.skeleton.names[j].c_str(); };
  std::printf(
      "%-24s %-26s %3zu frames: rotation %.2e rad (%s, frame %d), position %.2e m (%s, "
      "frame %d)\n",
      what, motion, frames, d.rotation, name(d.rotationJoint), d.rotationFrame, d.position,
      name(d.positionJoint), d.positionFrame);
}

// Every check below runs the default options: they must be the full egocentric retargeter.
TEST(RetargeterInvariants, DefaultOptionsAreTheFullEgocentricRetargeter) {
  const RetargetOptions options;
  EXPECT_EQ(options.mode, RetargetMode::kEgocentric);
  EXPECT_TRUE(options.usePlanes);
  EXPECT_EQ(options.passes, 2);
  EXPECT_TRUE(options.surfaceGap);
  EXPECT_TRUE(options.trunkClearance);
  EXPECT_TRUE(options.contactAnchor);
  EXPECT_TRUE(options.armPair);
}

TEST(RetargeterInvariants, SourceEqualsTargetGivesEveryShippedClipBack) {
  for (const char* motion : kShippedMotions) {
    Asset m = LoadShippedMotion(motion);
    ASSERT_FALSE(m.clips.empty()) << motion;
    Character c = Build(m);
    std::vector<std::vector<glm::mat4>> sourceWorld;
    auto got = RetargetWorld(c, m.clips[0], c, &sourceWorld);
    Deviation d = CompareWorld(sourceWorld, got, 1.0f);
    Print("identity", motion, got.size(), c, d);
    EXPECT_LT(d.rotation, kIdentityRotationTolerance) << motion;
    EXPECT_LT(d.position, kIdentityPositionTolerance) << motion;
  }
}

// Real mocap onto itself, with the surface gap off and on (the default): the source path scale
// is taken from the frame's own source pose (this skeleton's chest -> upperArm distance spans its
// animated shoulder joint), and the IK keeps straight limbs a fixed point (kIkFixedPointFraction).
TEST(RetargeterInvariants, SourceEqualsTargetGivesAMocapClipBack) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Asset m = LoadFile(test::SharedData(kMocapMotion));
  ASSERT_FALSE(m.clips.empty());
  Character c = Build(m);
  for (bool surfaceGap : {false, true}) {
    RetargetOptions options;
    options.surfaceGap = surfaceGap;
    std::vector<std::vector<glm::mat4>> sourceWorld;
    auto got = RetargetWorld(c, m.clips[0], c, &sourceWorld, options);
    Deviation d = CompareWorld(sourceWorld, got, 1.0f);
    Print(surfaceGap ? "identity (surface gap)" : "identity (no surface gap)", "boca", got.size(),
          c, d);
    EXPECT_LT(d.rotation, kIdentityRotationTolerance) << "surface gap " << surfaceGap;
    EXPECT_LT(d.position, kIdentityPositionTolerance) << "surface gap " << surfaceGap;
  }
}

// ---------------------------------------------------------------------------------------------
// Uniform scale: the target is the source character with every length times s (skeleton, bind
// pose, skin), calibrated from its own scaled skin.

Asset ScaledAsset(const Asset& asset, float s) {
  Asset out = asset;
  out.clips.clear();
  for (Transform& t : out.skeleton.restLocal) t.translation *= s;
  for (Transform& t : out.bindLocal) t.translation *= s;
  // Inverse bind matrix of a scaled skeleton with the same rotations: inverse([R, s p]) =
  // [R^T, -s R^T p], the translation column times s.
  for (Skin& skin : out.skins)
    for (glm::mat4& m : skin.inverseBindMatrices) m[3] = glm::vec4(s * glm::vec3(m[3]), 1.0f);
  for (MeshPrimitive& p : out.meshes)
    for (glm::vec3& v : p.positions) v *= s;
  return out;
}

TEST(RetargeterInvariants, UniformlyScaledTargetGivesEveryShippedClipScaled) {
  for (float s : {0.6f, 1.7f}) {
    for (const char* motion : kShippedMotions) {
      Asset m = LoadShippedMotion(motion);
      ASSERT_FALSE(m.clips.empty()) << motion;
      Character source = Build(m);
      Character target = Build(ScaledAsset(m, s));
      // The skin calibration must scale with the body, or the invariant cannot hold.
      ASSERT_EQ(target.surface.source, "skin");
      ASSERT_NEAR(target.hipsHeight, s * source.hipsHeight, 1e-5f);
      for (int v = 0; v < kTrunkVertexCount; ++v)
        ASSERT_LT(glm::length(target.surface.vertexOffsetCanonical[v] -
                              s * source.surface.vertexOffsetCanonical[v]),
                  1e-5f)
            << motion << " vertex " << v;
      for (int k = 0; k < kLimbSegmentCount; ++k)
        ASSERT_NEAR(target.surface.capsuleRadius[k], s * source.surface.capsuleRadius[k], 1e-6f);
      std::vector<std::vector<glm::mat4>> sourceWorld;
      auto got = RetargetWorld(source, m.clips[0], target, &sourceWorld);
      Deviation d = CompareWorld(sourceWorld, got, s);
      Print(s < 1.0f ? "scale 0.6" : "scale 1.7", motion, got.size(), source, d);
      EXPECT_LT(d.rotation, kScaleRotationTolerance) << motion << " scaled by " << s;
      EXPECT_LT(d.position, kScalePositionTolerance) << motion << " scaled by " << s;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Facing: the target is the source character turned about +Y (a VRM 0.x faces -Z), so the result
// is the source motion turned with it: the method works in the body's own frame
// (docs/choices.md "Canonical frames"), and root travel is turned into the target's facing.

Asset TurnedAsset(const Asset& asset, const glm::quat& turn) {
  Asset out = asset;
  out.clips.clear();
  for (size_t j = 0; j < out.skeleton.parents.size(); ++j) {
    if (out.skeleton.parents[j] >= 0) continue;
    for (std::vector<Transform>* rest : {&out.skeleton.restLocal, &out.bindLocal}) {
      if (j >= rest->size()) continue;
      Transform& t = (*rest)[j];
      t.rotation = glm::normalize(turn * t.rotation);
      t.translation = turn * t.translation;
    }
  }
  // Every bind global turns: inverse(T G) = inverse(G) inverse(T); the skin turns with it.
  const glm::mat4 unturn = glm::mat4_cast(glm::inverse(turn));
  for (Skin& skin : out.skins)
    for (glm::mat4& m : skin.inverseBindMatrices) m = m * unturn;
  for (MeshPrimitive& p : out.meshes) {
    for (glm::vec3& v : p.positions) v = turn * v;
    for (glm::vec3& n : p.normals) n = turn * n;
  }
  return out;
}

TEST(RetargeterInvariants, TurnedTargetGivesEveryShippedClipTurned) {
  for (float degrees : {180.0f, 90.0f}) {
    const glm::quat turn = glm::angleAxis(glm::radians(degrees), glm::vec3(0, 1, 0));
    const glm::mat4 turnMatrix = glm::mat4_cast(turn);
    for (const char* motion : kShippedMotions) {
      Asset m = LoadShippedMotion(motion);
      ASSERT_FALSE(m.clips.empty()) << motion;
      Character source = Build(m);
      Character target = Build(TurnedAsset(m, turn));
      ASSERT_EQ(target.surface.source, "skin");
      ASSERT_LT(glm::length(target.forwardWorld - turn * source.forwardWorld), 1e-6f) << motion;
      std::vector<std::vector<glm::mat4>> sourceWorld;
      auto got = RetargetWorld(source, m.clips[0], target, &sourceWorld);
      for (auto& frame : sourceWorld)
        for (glm::mat4& g : frame) g = turnMatrix * g;
      Deviation d = CompareWorld(sourceWorld, got, 1.0f);
      Print(degrees > 100.0f ? "turned 180" : "turned 90", motion, got.size(), source, d);
      // As tight as identity: measured 1.6e-6 rad, 5.6e-7 m.
      EXPECT_LT(d.rotation, kIdentityRotationTolerance) << motion << " turned " << degrees;
      EXPECT_LT(d.position, kIdentityPositionTolerance) << motion << " turned " << degrees;
    }
  }
}

// The same two invariants with the faces of the crude mesh fitted to the skin
// (CharacterOptions::fitTrunkFaces, docs/body-surface.md "Faces on the skin"): the fit must scale
// with the body (its weights are continuous, so float noise cannot pick another triangle) and
// leave source = target exact.
TEST(RetargeterInvariants, FacesOnTheSkinKeepIdentityAndScale) {
  for (const char* motion : kShippedMotions) {
    Asset m = LoadShippedMotion(motion);
    ASSERT_FALSE(m.clips.empty()) << motion;
    Character source = Build(m, /*fitTrunkFaces=*/true);
    std::vector<std::vector<glm::mat4>> sourceWorld;
    auto same = RetargetWorld(source, m.clips[0], source, &sourceWorld);
    Deviation identity = CompareWorld(sourceWorld, same, 1.0f);
    Print("identity, faces", motion, same.size(), source, identity);
    EXPECT_LT(identity.rotation, kIdentityRotationTolerance) << motion;
    EXPECT_LT(identity.position, kIdentityPositionTolerance) << motion;
    for (float s : {0.6f, 1.7f}) {
      Character target = Build(ScaledAsset(m, s), /*fitTrunkFaces=*/true);
      for (int v = 0; v < kTrunkVertexCount; ++v)
        ASSERT_LT(glm::length(target.surface.vertexOffsetCanonical[v] -
                              s * source.surface.vertexOffsetCanonical[v]),
                  1e-5f)
            << motion << " vertex " << v << " scaled by " << s;
      sourceWorld.clear();
      auto got = RetargetWorld(source, m.clips[0], target, &sourceWorld);
      Deviation d = CompareWorld(sourceWorld, got, s);
      Print(s < 1.0f ? "scale 0.6, faces" : "scale 1.7, faces", motion, got.size(), source, d);
      EXPECT_LT(d.rotation, kScaleRotationTolerance) << motion << " scaled by " << s;
      EXPECT_LT(d.position, kScalePositionTolerance) << motion << " scaled by " << s;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Mirror through the sagittal plane x = 0 of characters that face +Z with their left at +X
// (generator.h): M = diag(-1, 1, 1). A world matrix G becomes M G M on the mirrored joint, so
// with G_j = G_parent L_j the local transform becomes M L_j M as well (M M = I): translation
// (x, y, z) -> (-x, y, z), rotation q = (w, x, y, z) -> (w, x, -y, -z) (the axis is reflected
// and, M being improper, the angle negated). That is the mirrored pose of the mirrored joint
// whenever the rest is itself mirror symmetric (rest of mirror(j) = M rest(j) M), which
// ExpectMirrorSymmetric checks.

glm::vec3 Reflect(const glm::vec3& v) { return glm::vec3(-v.x, v.y, v.z); }
glm::quat ReflectRotation(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }
glm::mat4 ReflectMatrix(const glm::mat4& m) {
  glm::mat4 mirror(1.0f);
  mirror[0][0] = -1.0f;
  return mirror * m * mirror;
}

std::string SwapSide(const std::string& name) {
  for (auto [from, to] : {std::pair<const char*, const char*>{"left", "right"},
                          {"right", "left"},
                          {"Left", "Right"},
                          {"Right", "Left"}}) {
    const size_t at = name.find(from);
    if (at != std::string::npos)
      return name.substr(0, at) + to + name.substr(at + std::strlen(from));
  }
  return name;
}

// Joint index of each joint's mirror image, by name (-1 when there is none).
std::vector<int> MirrorJoints(const Skeleton& skeleton) {
  std::vector<int> mirror(skeleton.jointCount());
  for (int j = 0; j < skeleton.jointCount(); ++j)
    mirror[j] = skeleton.FindJoint(SwapSide(skeleton.names[j]));
  return mirror;
}

HumanBone MirrorBone(HumanBone b) {
  HumanBone out = b;
  EXPECT_TRUE(ParseHumanBoneName(SwapSide(HumanBoneName(b)), &out));
  return out;
}

AnimationClip MirrorClip(const AnimationClip& clip, const std::vector<int>& mirrorJoint) {
  AnimationClip out = clip;
  for (Track& track : out.tracks) {
    track.joint = mirrorJoint[track.joint];
    for (glm::vec4& v : track.values) {
      if (track.path == TrackPath::kTranslation) v.x = -v.x;
      if (track.path == TrackPath::kRotation) v = glm::vec4(v.x, -v.y, -v.z, v.w);  // (x, y, z, w)
    }
  }
  return out;
}

// The preconditions of the mirror invariant: the skeleton, its rest, the canonical frames and
// the body surface calibration are mirror symmetric.
void ExpectMirrorSymmetric(const Character& c, const char* what) {
  const std::vector<int> mirror = MirrorJoints(c.skeleton);
  for (int j = 0; j < c.skeleton.jointCount(); ++j) {
    const int m = mirror[j];
    ASSERT_GE(m, 0) << what << ": " << c.skeleton.names[j] << " has no mirror joint";
    ASSERT_EQ(mirror[m], j);
    const int p = c.skeleton.parents[j];
    ASSERT_EQ(c.skeleton.parents[m], p < 0 ? p : mirror[p]) << what << " " << c.skeleton.names[j];
    EXPECT_LT(glm::length(Reflect(c.restLocal[j].translation) - c.restLocal[m].translation), 1e-5f)
        << what << " " << c.skeleton.names[j];
    EXPECT_LT(
        AngleOf(glm::inverse(ReflectRotation(c.restLocal[j].rotation)) * c.restLocal[m].rotation),
        1e-5f)
        << what << " " << c.skeleton.names[j];
    EXPECT_LT(glm::length(Reflect(PositionOf(c.restGlobal[j])) - PositionOf(c.restGlobal[m])),
              1e-5f)
        << what << " " << c.skeleton.names[j];
  }
  for (int b = 0; b < kHumanBoneCount; ++b) {
    const HumanBone bone = static_cast<HumanBone>(b);
    EXPECT_EQ(c.resolvedJoint[Index(MirrorBone(bone))], mirror[c.resolvedJoint[b]]);
    // Canonical frames: +Y along the bone and +Z forward on both sides, so C(mirror b) = M C(b) M.
    EXPECT_LT(AngleOf(glm::inverse(ReflectRotation(c.jointToCanonical[b])) *
                      c.jointToCanonical[Index(MirrorBone(bone))]),
              1e-5f)
        << what << " " << HumanBoneName(bone);
  }
  // Offsets in the anchor's canonical frame: mirror(v) sits at M C o = (M C M)(M o).
  for (int v = 0; v < kTrunkVertexCount; ++v)
    EXPECT_LT(glm::length(Reflect(c.surface.vertexOffsetCanonical[v]) -
                          c.surface.vertexOffsetCanonical[MirroredTrunkVertex(v)]),
              1e-5f)
        << what << " vertex " << GetTrunkTopology().vertexName[v];
  for (int s = 0; s < kLimbSegmentCount; ++s)
    EXPECT_NEAR(c.surface.capsuleRadius[s],
                c.surface.capsuleRadius[Index(MirroredSegment(static_cast<LimbSegment>(s)))], 1e-6f)
        << what << " " << LimbSegmentName(static_cast<LimbSegment>(s));
}

// The generated skins have mirror-symmetric vertices but not triangles (each quad of the body
// parts is split along the same diagonal in index order, which mirrors to the other diagonal):
// the calibration rays meet slightly different facets on the two sides, and the calibrated
// surface is asymmetric by up to ~0.15 mm. The invariant is about the retargeter, so its
// characters take the calibration averaged with its mirror image; the shipped calibration is
// measured too, against a looser bound.
BodySurfaceCalibration SymmetrizedCalibration(const BodySurfaceCalibration& c) {
  BodySurfaceCalibration out = c;
  for (int v = 0; v < kTrunkVertexCount; ++v)
    out.vertexOffsetCanonical[v] =
        0.5f *
        (c.vertexOffsetCanonical[v] + Reflect(c.vertexOffsetCanonical[MirroredTrunkVertex(v)]));
  for (int k = 0; k < kLimbSegmentCount; ++k)
    out.capsuleRadius[k] =
        0.5f *
        (c.capsuleRadius[k] + c.capsuleRadius[Index(MirroredSegment(static_cast<LimbSegment>(k)))]);
  // The hands and feet: each support point the mean of its own and the other side's point in the
  // mirrored direction, reflected (the effector extent reads them in the mirrored frame).
  for (int limb = 0; limb < kLimbCount; ++limb) {
    const EffectorShape& own = c.effector[limb];
    const EffectorShape& other = c.effector[limb ^ 1];  // left/right pairs: 0-1, 2-3
    EffectorShape& shape = out.effector[limb];
    for (int k = 0; k < kEffectorDirectionCount; ++k) {
      const glm::vec3 u = EffectorDirection(k);
      int m = k;
      for (int j = 0; j < kEffectorDirectionCount; ++j)
        if (glm::length(EffectorDirection(j) - glm::vec3(-u.x, u.y, u.z)) < 1e-6f) m = j;
      shape.pointCanonical[k] = 0.5f * (own.pointCanonical[k] + Reflect(other.pointCanonical[m]));
    }
    for (int p = 0; p < kContactPointCount; ++p)
      shape.contactPointCanonical[p] =
          0.5f * (own.contactPointCanonical[p] + Reflect(other.contactPointCanonical[p]));
  }
  out.source = "file";
  return out;
}

Character BuildSymmetric(const Asset& asset) {
  Character skin = Build(asset);
  const BodySurfaceCalibration calibration = SymmetrizedCalibration(skin.surface);
  CharacterOptions options;
  options.calibration = &calibration;
  auto c = BuildCharacter(asset, options);
  EXPECT_TRUE(c.ok()) << c.message();
  return c.ok() ? *c : Character();
}

class MirrorInvariant : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Asset performer = LoadFile(test::SourcePath("assets/characters/performer.glb"));
    performer_ = BuildSymmetric(performer);
    shippedPerformer_ = Build(performer);
    for (const char* name : {"child", "alien", "woman"}) {
      const Asset a = LoadFile(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
      targets_[name] = BuildSymmetric(a);
      shippedTargets_[name] = Build(a);
    }
  }
  static Character performer_, shippedPerformer_;
  static std::map<std::string, Character> targets_, shippedTargets_;
};
Character MirrorInvariant::performer_;
Character MirrorInvariant::shippedPerformer_;
std::map<std::string, Character> MirrorInvariant::targets_;
std::map<std::string, Character> MirrorInvariant::shippedTargets_;

TEST_F(MirrorInvariant, CharactersAreMirrorSymmetric) {
  ExpectMirrorSymmetric(performer_, "performer");
  for (const auto& [name, c] : targets_) ExpectMirrorSymmetric(c, name.c_str());
  // What the symmetrization changed: the shipped calibration's asymmetry.
  for (const auto& [name, c] : shippedTargets_) {
    float worst = 0.0f;
    for (int v = 0; v < kTrunkVertexCount; ++v)
      worst = std::max(worst, glm::length(c.surface.vertexOffsetCanonical[v] -
                                          targets_[name].surface.vertexOffsetCanonical[v]));
    std::printf("%s: shipped calibration off its symmetrization by %.2e m\n", name.c_str(), worst);
    EXPECT_LT(worst, 1e-3f) << name;
  }
}

// The helper itself: mirroring twice gives the clip back, and the forward kinematics of the
// mirrored clip put every joint at the reflection of its mirror joint.
TEST_F(MirrorInvariant, MirroredClipIsTheReflectedMotion) {
  for (const char* motion : kAsymmetricMotions) {
    Asset m = LoadShippedMotion(motion);
    ASSERT_FALSE(m.clips.empty());
    Character c = Build(m);
    const std::vector<int> mirror = MirrorJoints(c.skeleton);
    const AnimationClip& clip = m.clips[0];
    const AnimationClip mirrored = MirrorClip(clip, mirror);
    const AnimationClip twice = MirrorClip(mirrored, mirror);
    ASSERT_EQ(twice.tracks.size(), clip.tracks.size());
    for (size_t t = 0; t < clip.tracks.size(); ++t) {
      EXPECT_EQ(twice.tracks[t].joint, clip.tracks[t].joint);
      EXPECT_EQ(twice.tracks[t].values, clip.tracks[t].values);
    }
    const int n = c.skeleton.jointCount();
    std::vector<Transform> local(n), localMirrored(n);
    std::vector<glm::mat4> world(n), worldMirrored(n);
    float worst = 0.0f, worstRotation = 0.0f, asymmetry = 0.0f;
    for (int f = 0; f < clip.frameCount(); ++f) {
      ASSERT_OK(SampleClip(c.skeleton, clip, f / clip.frameRate, local));
      ASSERT_OK(SampleClip(c.skeleton, mirrored, f / clip.frameRate, localMirrored));
      ASSERT_OK(ComputeGlobalMatrices(c.skeleton, local, world));
      ASSERT_OK(ComputeGlobalMatrices(c.skeleton, localMirrored, worldMirrored));
      for (int j = 0; j < n; ++j) {
        const glm::mat4 expected = ReflectMatrix(world[j]);
        worst = std::max(worst,
                         glm::length(PositionOf(expected) - PositionOf(worldMirrored[mirror[j]])));
        worstRotation = std::max(worstRotation, AngleOf(glm::inverse(RotationOf(expected)) *
                                                        RotationOf(worldMirrored[mirror[j]])));
        asymmetry =
            std::max(asymmetry, glm::length(PositionOf(world[j]) - PositionOf(worldMirrored[j])));
      }
    }
    EXPECT_LT(worst, 1e-5f) << motion;
    EXPECT_LT(worstRotation, 1e-5f) << motion;
    EXPECT_GT(asymmetry, 0.05f) << motion << " is too symmetric to test the mirror invariant";
  }
}

struct MirrorDeviation {
  float position = 0.0f;
  float rotation = 0.0f;
  std::string joint;
  int frame = -1;
};

MirrorDeviation CheckMirror(const Character& source, const AnimationClip& clip,
                            const Character& target, const RetargetOptions& options = {}) {
  const AnimationClip mirrored = MirrorClip(clip, MirrorJoints(source.skeleton));
  const std::vector<int> mirror = MirrorJoints(target.skeleton);
  auto got = RetargetWorld(source, clip, target, nullptr, options);
  auto gotMirrored = RetargetWorld(source, mirrored, target, nullptr, options);
  MirrorDeviation d;
  EXPECT_EQ(got.size(), gotMirrored.size());
  for (size_t f = 0; f < std::min(got.size(), gotMirrored.size()); ++f) {
    for (size_t j = 0; j < got[f].size(); ++j) {
      const glm::mat4 expected = ReflectMatrix(got[f][j]);
      const glm::mat4& actual = gotMirrored[f][mirror[j]];
      const float e = glm::length(PositionOf(expected) - PositionOf(actual));
      if (e > d.position) {
        d.position = e;
        d.joint = target.skeleton.names[j];
        d.frame = static_cast<int>(f);
      }
      d.rotation =
          std::max(d.rotation, AngleOf(glm::inverse(RotationOf(expected)) * RotationOf(actual)));
    }
  }
  return d;
}

// Both clips retargeted with the symmetrized characters (tight bound) and with the shipped ones
// (their calibration asymmetry included, looser bound).
void CheckMirrorOnEveryTarget(const char* motion, const Character& source,
                              const Character& shippedSource, const AnimationClip& clip,
                              const std::map<std::string, Character>& targets,
                              const std::map<std::string, Character>& shippedTargets) {
  for (const auto& [name, target] : targets) {
    MirrorDeviation d = CheckMirror(source, clip, target);
    MirrorDeviation shipped = CheckMirror(shippedSource, clip, shippedTargets.at(name));
    std::printf(
        "mirror %-26s onto %-6s: position %.2e m (%s frame %d), rotation %.2e rad; "
        "shipped calibration %.2e m, %.2e rad\n",
        motion, name.c_str(), d.position, d.joint.c_str(), d.frame, d.rotation, shipped.position,
        shipped.rotation);
    EXPECT_LT(d.position, kMirrorPositionTolerance) << motion << " onto " << name;
    EXPECT_LT(d.rotation, kMirrorRotationTolerance) << motion << " onto " << name;
    EXPECT_LT(shipped.position, kShippedMirrorPositionTolerance) << motion << " onto " << name;
    EXPECT_LT(shipped.rotation, kShippedMirrorRotationTolerance) << motion << " onto " << name;
  }
}

TEST_F(MirrorInvariant, MirroredShippedClipsGiveMirroredResults) {
  for (const char* motion : kAsymmetricMotions) {
    Asset m = LoadShippedMotion(motion);
    ASSERT_FALSE(m.clips.empty());
    CheckMirrorOnEveryTarget(motion, BuildSymmetric(m), Build(m), m.clips[0], targets_,
                             shippedTargets_);
  }
}

TEST_F(MirrorInvariant, MirroredMocapClipGivesMirroredResults) {
  EGOMAP_REQUIRE_SHARED_DATA();
  // The mocap performer is not symmetric: its motion is first carried onto our (symmetric)
  // performer by the base retarget, which gives a real asymmetric motion on a symmetric body.
  Asset m = LoadFile(test::SharedData(kMocapMotion));
  ASSERT_FALSE(m.clips.empty());
  Character mocap = Build(m);
  RetargetOptions baseline;
  baseline.mode = RetargetMode::kBaseline;
  auto toPerformer = Retargeter::Create(mocap, performer_, baseline);
  ASSERT_OK(toPerformer);
  auto clip = (*toPerformer)->RetargetClip(m.clips[0]);
  ASSERT_OK(clip);
  CheckMirrorOnEveryTarget("boca (mocap)", performer_, shippedPerformer_, *clip, targets_,
                           shippedTargets_);
}

}  // namespace
}  // namespace egomap
