// The hands and feet as elements of their own (docs/body-surface.md "Hands and feet"): fitted to
// the generated characters' skin, estimated from measurements and bones, the calibration JSON, the
// extent function, and degenerate skins (an estimate and a warning, never NaN or a crash).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "engine/body_surface_internal.h"
#include "engine/calibration.h"
#include "egomap/character.h"
#include "egomap/generator.h"
#include "egomap/io.h"
#include "engine/geometry.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

const ShippedCharacter& Shipped(const std::string& name) {
  static const std::vector<ShippedCharacter> all = ShippedCharacters();
  for (const ShippedCharacter& c : all)
    if (c.name == name) return c;
  static ShippedCharacter none;
  ADD_FAILURE() << "no shipped character " << name;
  return none;
}

Asset Generated(const std::string& name) {
  Expected<Asset> asset = GenerateCharacter(Shipped(name).measurements, GeneratorOptions{name});
  EXPECT_TRUE(asset.ok()) << asset.message();
  return asset.ok() ? *asset : Asset{};
}

int Part(const Asset& asset, const std::string& name) {
  for (size_t i = 0; i < asset.meshes.size(); ++i)
    if (asset.meshes[i].name == name) return static_cast<int>(i);
  return -1;
}

bool AllFinite(const BodySurfaceCalibration& c) {
  for (float r : c.capsuleRadius)
    if (!std::isfinite(r) || !(r > 0.0f)) return false;
  for (const glm::vec3& v : c.vertexOffsetCanonical)
    if (!IsFinite(v)) return false;
  for (const EffectorShape& e : c.effector) {
    if (!e.calibrated) return false;
    for (const glm::vec3& p : e.pointCanonical)
      if (!IsFinite(p)) return false;
    for (const glm::vec3& p : e.contactPointCanonical)
      if (!IsFinite(p)) return false;
  }
  return true;
}

bool HasWarning(const BodySurfaceCalibration& c, const std::string& text) {
  for (const std::string& w : c.warnings)
    if (w.find(text) != std::string::npos) return true;
  for (const std::string& w : c.effectorWarnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

// The generated hand is a mitten along the arm (canonical +Y), palm down (canonical X: left hand
// +X, right hand -X), handLength long, 0.075 of it thick on each side mid-palm
// (core/src/generator/character_generator.cc); the foot runs from 0.22 of its length behind the
// ankle to the toe tip, the sole on the floor.
TEST(Effector, FittedToTheGeneratedSkin) {
  for (const char* name : {"performer", "child", "alien", "woman"}) {
    SCOPED_TRACE(name);
    const BodyMeasurements m = *CompleteMeasurements(Shipped(name).measurements);
    const Asset asset = Generated(name);
    Expected<Character> c = BuildCharacter(asset);
    ASSERT_OK(c);
    const BodySurfaceCalibration& cal = c->surface;
    for (const std::string& w : cal.warnings) ADD_FAILURE() << w;
    for (const std::string& w : cal.effectorWarnings) ADD_FAILURE() << w;
    ASSERT_TRUE(AllFinite(cal));
    for (Limb hand : {Limb::kLeftArm, Limb::kRightArm}) {
      const EffectorShape& e = cal.effector[Index(hand)];
      const float palmSign = hand == Limb::kLeftArm ? 1.0f : -1.0f;
      // Fingertip: the hand length along the arm (last ring at 0.95 of it, its cap 0.05).
      EXPECT_NEAR(EffectorExtent(e, {0, 1, 0}), m.handLength, 0.02f * m.handLength);
      // Toward the palm: the wrist ring's 0.75 LAR (thicker than the mid-palm's 0.075 hl).
      EXPECT_NEAR(EffectorExtent(e, {palmSign, 0, 0}),
                  std::max(0.75f * m.lowerArmRadius, 0.075f * m.handLength),
                  0.15f * m.lowerArmRadius);
      // The palm contact point is on the palm side, mid-hand, on the skin.
      const glm::vec3 palm = e.contactPointCanonical[0];
      EXPECT_GT(palm.x * palmSign, 0.5f * 0.075f * m.handLength);
      EXPECT_GT(palm.y, 0.2f * m.handLength);
      EXPECT_LT(palm.y, 0.65f * m.handLength);
      EXPECT_LT(e.contactPointCanonical[1].x * palmSign, 0.0f);  // back of the hand
      EXPECT_NEAR(e.contactPointCanonical[2].y, m.handLength, 0.02f * m.handLength);
      // Mirror: the right hand is the left one with canonical x negated.
      const EffectorShape& left = cal.effector[Index(Limb::kLeftArm)];
      for (int k = 0; k < kEffectorDirectionCount; ++k) {
        const glm::vec3 u = EffectorDirection(k);
        EXPECT_NEAR(EffectorExtent(left, u),
                    EffectorExtent(cal.effector[Index(Limb::kRightArm)], {-u.x, u.y, u.z}),
                    1e-5f);
      }
    }
    for (Limb foot : {Limb::kLeftLeg, Limb::kRightLeg}) {
      const EffectorShape& e = cal.effector[Index(foot)];
      // Canonical foot frame: +Y down the shank (the sole), +Z forward.
      const float ankle = c->restPose.positionWorld[Index(HumanBone::kLeftFoot)].y;
      EXPECT_NEAR(EffectorExtent(e, {0, 1, 0}), ankle, 0.1f * ankle);
      // Rings from 0.06 to 0.94 of the length from 0.22 of it behind the ankle, caps 0.06.
      EXPECT_NEAR(EffectorExtent(e, {0, 0, 1}), 0.78f * m.footLength, 0.02f * m.footLength);
      EXPECT_NEAR(EffectorExtent(e, {0, 0, -1}), 0.22f * m.footLength, 0.02f * m.footLength);
      EXPECT_LT(e.contactPointCanonical[0].z, 0.0f);  // heel behind the ankle
      EXPECT_GT(e.contactPointCanonical[2].z, 0.6f * m.footLength);
      EXPECT_NEAR(e.contactPointCanonical[1].y, ankle, 0.15f * ankle);  // the sole, on the floor
    }
  }
}

// Every humanoid skinned character of ../shared/data: the two hands (feet) are calibrated alike
// (both from the skin or both estimated), and their contact points are the faces' centres, not a
// lone vertex: the palm and the back of the hand on their sides at the palm's centre, the two
// hands' palms mirror images (canonical x negated) within what the skins differ by (CesiumMan's
// wrists 0.5 cm), the sole under the ball of the foot, ahead of the ankle and below it. Before,
// CesiumMan's two palm points were 6 cm apart, RiggedFigure's palm and sole were the first vertex
// (at the wrist, behind the ankle), valid_White_F's palm was the thumb tip, and stamenov_girl had
// an estimated left hand beside a fitted right one.
TEST(Effector, RealSkinsGiveMirroredFaceCentres) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* name : {"khronos_CesiumMan.glb", "khronos_RiggedFigure.glb", "quaternius_Robot.glb",
                           "quaternius_Wizard.glb", "stamenov_girl.glb", "valid_White_F_2_Busi.glb",
                           "valid_White_M_2_Medi.glb", "vrmc_isBinary_Overrides.vrm"}) {
    SCOPED_TRACE(name);
    Expected<Asset> asset =
        LoadAsset(test::ReadBytes(test::SharedData(std::string("characters/") + name)));
#if defined(EGOMAP_NO_MESHOPT) || defined(__EMSCRIPTEN__)
    // A build without meshoptimizer cannot read the VALID avatars (gltf_io_test checks its error).
    if (!asset.ok() && asset.message().find("EXT_meshopt_compression") != std::string::npos) continue;
#endif
    ASSERT_OK(asset);
    Expected<Character> c = BuildCharacter(*asset);
    ASSERT_OK(c);
    const BodySurfaceCalibration& cal = c->surface;
    ASSERT_TRUE(AllFinite(cal));
    for (Limb first : {Limb::kLeftArm, Limb::kLeftLeg}) {
      const Limb second = static_cast<Limb>(Index(first) + 1);
      EXPECT_EQ(HasWarning(cal, std::string(EffectorName(first)) + ": "),
                HasWarning(cal, std::string(EffectorName(second)) + ": "));
    }
    const EffectorShape& left = cal.effector[Index(Limb::kLeftArm)];
    const EffectorShape& right = cal.effector[Index(Limb::kRightArm)];
    const float reach = EffectorExtent(left, {0, 1, 0});
    for (const EffectorShape* e : {&left, &right}) {
      const float palmSign = e->contactPointCanonical[0].x >= 0.0f ? 1.0f : -1.0f;
      EXPECT_LT(e->contactPointCanonical[1].x * palmSign, 0.0f);  // back on the other side
      for (int k = 0; k < 2; ++k) {
        EXPECT_GT(e->contactPointCanonical[k].y, 0.2f * reach);
        EXPECT_LT(e->contactPointCanonical[k].y, 0.45f * reach);
      }
    }
    for (int k = 0; k < kContactPointCount; ++k) {
      const glm::vec3 a = left.contactPointCanonical[k], b = right.contactPointCanonical[k];
      EXPECT_LT(glm::length(a - glm::vec3(-b.x, b.y, b.z)), 0.06f * reach)
          << ContactPointName(Limb::kLeftArm, k);
    }
    for (Limb foot : {Limb::kLeftLeg, Limb::kRightLeg}) {
      const EffectorShape& e = cal.effector[Index(foot)];
      const glm::quat toCanonical =
          glm::inverse(c->restPose.rotationWorld[Index(LimbEndBone(foot))]);
      const glm::vec3 down = toCanonical * -c->upWorld, forward = toCanonical * c->forwardWorld;
      const glm::vec3 sole = e.contactPointCanonical[1];
      EXPECT_GT(glm::dot(sole, forward), 0.0f) << EffectorName(foot);
      EXPECT_GT(glm::dot(sole, down), 0.5f * EffectorExtent(e, down)) << EffectorName(foot);
    }
  }
}

// Measurements and bones give the same element set, with estimated sizes.
TEST(Effector, EstimatedFromMeasurementsAndBones) {
  const BodyMeasurements m = *CompleteMeasurements(Shipped("child").measurements);
  const Asset asset = Generated("child");
  Expected<Character> c = BuildCharacter(asset);
  ASSERT_OK(c);
  Expected<BodySurfaceCalibration> fromMeasurements = CalibrateFromMeasurements(*c, m);
  Expected<BodySurfaceCalibration> fromBones = CalibrateFromBones(*c);
  ASSERT_OK(fromMeasurements);
  ASSERT_OK(fromBones);
  ASSERT_TRUE(AllFinite(*fromMeasurements));
  ASSERT_TRUE(AllFinite(*fromBones));
  const EffectorShape& hand = fromMeasurements->effector[Index(Limb::kLeftArm)];
  EXPECT_NEAR(EffectorExtent(hand, {0, 1, 0}), m.handLength, 1e-5f);
  EXPECT_NEAR(EffectorExtent(hand, {1, 0, 0}), 0.85f * m.lowerArmRadius, 1e-5f);  // wrist ring
  // Bones: the hand length is 0.108 of the height.
  EXPECT_NEAR(EffectorExtent(fromBones->effector[Index(Limb::kRightArm)], {0, 1, 0}),
              0.108f * c->height, 1e-5f);
  // The estimate is within a quarter of the fitted skin's extents in the 26 directions.
  const BodySurfaceCalibration& skin = c->surface;
  for (int l = 0; l < kEffectorCount; ++l)
    for (int k = 0; k < kEffectorDirectionCount; ++k) {
      const glm::vec3 u = EffectorDirection(k);
      const float fitted = EffectorExtent(skin.effector[l], u);
      EXPECT_NEAR(EffectorExtent(fromMeasurements->effector[l], u), fitted,
                  std::max(0.25f * fitted, 0.015f))
          << EffectorName(static_cast<Limb>(l)) << " direction " << k;
    }
}

TEST(Effector, CalibrationJsonRoundTrip) {
  Expected<Character> c = BuildCharacter(Generated("woman"));
  ASSERT_OK(c);
  const std::string json = WriteCalibrationJson(c->surface);
  EXPECT_NE(json.find("\"effectors\""), std::string::npos);
  EXPECT_NE(json.find("\"backOfHand\""), std::string::npos);
  EXPECT_NE(json.find("\"heel\""), std::string::npos);
  Expected<BodySurfaceCalibration> back = ParseCalibrationJson(json);
  ASSERT_OK(back);
  EXPECT_EQ(WriteCalibrationJson(*back), json);
  for (int l = 0; l < kEffectorCount; ++l) {
    EXPECT_TRUE(back->effector[l].calibrated);
    for (int k = 0; k < kEffectorDirectionCount; ++k)
      EXPECT_EQ(back->effector[l].pointCanonical[k], c->surface.effector[l].pointCanonical[k]);
  }
  // A file without effectors (written before they existed) still reads; BuildCharacter then
  // estimates them, with a warning.
  BodySurfaceCalibration old = c->surface;
  for (EffectorShape& e : old.effector) e.calibrated = false;
  Expected<BodySurfaceCalibration> parsedOld = ParseCalibrationJson(WriteCalibrationJson(old));
  ASSERT_OK(parsedOld);
  EXPECT_FALSE(parsedOld->effector[0].calibrated);
  CharacterOptions options;
  options.calibration = &*parsedOld;
  Expected<Character> withOld = BuildCharacter(Generated("woman"), options);
  ASSERT_OK(withOld);
  EXPECT_TRUE(AllFinite(withOld->surface));
  EXPECT_TRUE(HasWarning(withOld->surface, "leftHand: not in the calibration file"));
  // Bad effectors are errors naming the key.
  std::string bad = json;
  const size_t at = bad.find("\"palm\"");
  ASSERT_NE(at, std::string::npos);
  bad.replace(at, 6, "\"palms\"");
  Expected<BodySurfaceCalibration> parsedBad = ParseCalibrationJson(bad);
  ASSERT_FALSE(parsedBad.ok());
  EXPECT_NE(parsedBad.message().find("effectors.leftHand: unknown key 'palms'"), std::string::npos)
      << parsedBad.message();
  EXPECT_NE(parsedBad.message().find("effectors.leftHand.palm must be"), std::string::npos);
}

// Degenerate skins get an estimate and a warning: the calibration is finite and a whole clip
// retargets onto them with finite output.
void ExpectUsable(const Asset& asset, const std::string& warning) {
  Expected<Character> c = BuildCharacter(asset);
  ASSERT_OK(c);
  EXPECT_TRUE(AllFinite(c->surface));
  if (!warning.empty()) {
    std::string all;
    for (const std::string& w : c->surface.warnings) all += w + " | ";
    for (const std::string& w : c->surface.effectorWarnings) all += w + " | ";
    EXPECT_TRUE(HasWarning(c->surface, warning)) << all;
  }
  Expected<Character> source = BuildCharacter(Generated("performer"));
  ASSERT_OK(source);
  Expected<std::unique_ptr<Retargeter>> r = Retargeter::Create(*source, *c, {});
  ASSERT_OK(r);
  auto motions = GenerateMotions(Generated("performer"));
  ASSERT_OK(motions);
  std::vector<Transform> in(source->skeleton.jointCount()), out(c->skeleton.jointCount());
  for (const GeneratedMotion& m : *motions) {
    if (m.name != "hand_over_mouth" && m.name != "hands_on_belly") continue;
    for (float t = 0.0f; t < m.clip.duration; t += 0.25f) {
      ASSERT_OK(SampleClip(source->skeleton, m.clip, t, in));
      ASSERT_OK((*r)->Retarget(in, out));
      for (const Transform& x : out) ASSERT_TRUE(IsFinite(x.translation) && IsFinite(x.rotation));
    }
  }
}

TEST(EffectorDegenerate, HandWithThreeVertices) {
  Asset asset = Generated("child");
  MeshPrimitive& hand = asset.meshes[Part(asset, "leftHand")];
  hand.positions.resize(3);
  hand.jointIndices.resize(3);
  hand.weights.resize(3);
  hand.indices = {0, 1, 2};
  ExpectUsable(asset, "leftHand: ");
}

TEST(EffectorDegenerate, BoneOnlyHandsAndFeet) {
  Asset asset = Generated("alien");
  for (const char* name : {"leftHand", "rightHand", "leftFoot", "rightFoot"})
    asset.meshes.erase(asset.meshes.begin() + Part(asset, name));
  ExpectUsable(asset, "rightFoot: ");
}

TEST(EffectorDegenerate, ZeroWeightVertices) {
  Asset asset = Generated("woman");
  for (const char* name : {"rightHand", "head"})
    for (glm::vec4& w : asset.meshes[Part(asset, name)].weights) w = glm::vec4(0.0f);
  ExpectUsable(asset, "rightHand: ");
}

TEST(EffectorDegenerate, NonManifoldMesh) {
  // Every triangle of the hands and the torso three times (edges shared by six faces), plus
  // degenerate triangles (a vertex repeated): the fit reads vertices, the rays both faces.
  Asset asset = Generated("child");
  for (const char* name : {"leftHand", "rightHand", "torso"}) {
    MeshPrimitive& mesh = asset.meshes[Part(asset, name)];
    const std::vector<uint32_t> once = mesh.indices;
    for (int copy = 0; copy < 2; ++copy)
      mesh.indices.insert(mesh.indices.end(), once.begin(), once.end());
    for (uint32_t i = 0; i + 1 < 30 && i + 1 < mesh.positions.size(); ++i)
      mesh.indices.insert(mesh.indices.end(), {i, i, i + 1});
  }
  Expected<Character> plain = BuildCharacter(Generated("child"));
  Expected<Character> c = BuildCharacter(asset);
  ASSERT_OK(plain);
  ASSERT_OK(c);
  for (int l = 0; l < kEffectorCount; ++l)
    for (int k = 0; k < kEffectorDirectionCount; ++k)
      EXPECT_EQ(c->surface.effector[l].pointCanonical[k], plain->surface.effector[l].pointCanonical[k]);
  ExpectUsable(asset, "");
}

TEST(EffectorDegenerate, SkinFarFromItsBones) {
  // The whole skin 3 m ahead of its skeleton: nothing of it is near the bones.
  Asset asset = Generated("performer");
  for (MeshPrimitive& mesh : asset.meshes)
    for (glm::vec3& p : mesh.positions) p += glm::vec3(0.0f, 0.0f, 3.0f);
  ExpectUsable(asset, "leftHand: 0 skin vertices near the joint");
  Expected<Character> c = BuildCharacter(asset);
  ASSERT_OK(c);
  EXPECT_TRUE(HasWarning(c->surface, "capsule leftUpperArm: the skin is"));
  EXPECT_TRUE(HasWarning(c->surface, "head centre estimated"));
  // The estimate's head is where the skeleton's head is, not 3 m away.
  PosedSurface posed;
  PoseBodySurface(c->surface, c->restPose, &posed);
  const glm::vec3 head = c->restPose.positionWorld[Index(HumanBone::kHead)];
  EXPECT_LT(glm::length(posed.verticesWorld[FindTrunkVertex("mouth")] - head), 0.2f);
}

// The paper switch turns every extension off.
TEST(Effector, PaperOptionsAreThePlainMethod) {
  RetargetOptions o;
  o.paper = true;
  const RetargetOptions p = PaperOptions(o);
  EXPECT_FALSE(p.surfaceGap || p.effectorExtent || p.trunkClearance || p.contactAnchor ||
               p.armPair);
  EXPECT_EQ(p.passes, 1);
  EXPECT_EQ(p.importanceCutoff, 0.0f);
  EXPECT_TRUE(p.usePlanes);
  const RetargetOptions same = PaperOptions(RetargetOptions{});
  EXPECT_TRUE(same.surfaceGap && same.trunkClearance && same.contactAnchor && same.armPair);
  EXPECT_EQ(same.passes, 2);
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// Mean |distance| of the trunk/head skin vertices (hips .. head owners) to the crude mesh.
float MeanSkinToMesh(const Character& c, const Asset& asset) {
  PosedSurface posed;
  PoseBodySurface(c.surface, c.restPose, &posed);
  const float bottom = glm::dot(posed.verticesWorld[FindTrunkVertex("hipFront")], c.upWorld);
  double sum = 0.0;
  int count = 0;
  for (const char* part : {"torso", "head", "neck"}) {
    for (const glm::vec3& p : asset.meshes[Part(asset, part)].positions) {
      if (glm::dot(p, c.upWorld) < bottom) continue;
      sum += std::fabs(SignedDistanceToTrunk(p, posed).signedDistance);
      ++count;
    }
  }
  return static_cast<float>(sum / std::max(count, 1));
}

// The faces on the skin (FitTrunkFacesToSkin): the crude mesh comes nearer the skin, and a
// symmetric skin keeps a symmetric mesh.
TEST(FacesOnTheSkin, MeshComesNearerTheSkinAndStaysSymmetric) {
  for (const char* name : {"performer", "child", "woman", "alien"}) {
    SCOPED_TRACE(name);
    const Asset asset = Generated(name);
    CharacterOptions rayOptions;
    rayOptions.fitTrunkFaces = false;
    Expected<Character> rays = BuildCharacter(asset, rayOptions);
    CharacterOptions options;
    options.fitTrunkFaces = true;
    Expected<Character> faces = BuildCharacter(asset, options);
    ASSERT_OK(rays);
    ASSERT_OK(faces);
    const float before = MeanSkinToMesh(*rays, asset), after = MeanSkinToMesh(*faces, asset);
    std::printf("%-9s mean |skin - crude mesh| %.2f cm rays, %.2f cm faces on the skin\n", name,
                100 * before, 100 * after);
    EXPECT_LT(after, 0.8f * before);
    for (int v = 0; v < kTrunkVertexCount; ++v) {
      glm::vec3 mirrored = faces->surface.vertexOffsetCanonical[MirroredTrunkVertex(v)];
      mirrored.x = -mirrored.x;
      EXPECT_LT(glm::length(faces->surface.vertexOffsetCanonical[v] - mirrored), 1e-3f) << v;
    }
  }
}

// The same fit on a body without skin (FitTrunkFacesToBody): a BVH source's vertices lie on the
// analytic body (elliptic rings, head ellipsoid) and its faces are chords inside it, so every
// vertex the fit moves goes outward along its ray, by less than the three passes' 0.06 H, and the
// mesh stays symmetric; the other calibration fields are untouched.
TEST(FacesOnTheSkin, BoneEstimatedBodyGetsItsFacesOnItsAnalyticBody) {
  LoadOptions load;
  load.name = "hands_on_belly.bvh";
  Expected<Asset> loaded =
      LoadAsset(test::ReadBytes(test::SourcePath("assets/motions/hands_on_belly.bvh")), load);
  ASSERT_OK(loaded);
  const Asset& asset = *loaded;
  CharacterOptions rayOptions;
  rayOptions.fitTrunkFaces = false;
  CharacterOptions faceOptions;
  faceOptions.fitTrunkFaces = true;
  Expected<Character> rays = BuildCharacter(asset, rayOptions);
  Expected<Character> faces = BuildCharacter(asset, faceOptions);
  ASSERT_OK(rays);
  ASSERT_OK(faces);
  ASSERT_EQ(rays->surface.source, "bones");
  PosedSurface before, after;
  PoseBodySurface(rays->surface, rays->restPose, &before);
  PoseBodySurface(faces->surface, faces->restPose, &after);
  const float H = rays->height;
  int moved = 0;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const glm::vec3 shift = after.verticesWorld[v] - before.verticesWorld[v];
    if (glm::length(shift) < 1e-4f * H) continue;
    ++moved;
    // Outward: along the vertex's own ray (body frame x = left, y = up, z = forward).
    const glm::vec3 dirBody = internal::SpecDirectionBody(internal::GetTrunkVertexSpec(v));
    const glm::vec3 up = rays->upWorld, forward = rays->forwardWorld;
    const glm::vec3 ray = glm::cross(up, forward) * dirBody.x + up * dirBody.y + forward * dirBody.z;
    EXPECT_GT(glm::dot(shift, ray), 0.99f * glm::length(shift)) << v;
    EXPECT_LT(glm::length(shift), 0.06f * H) << v;
    glm::vec3 mirrored = faces->surface.vertexOffsetCanonical[MirroredTrunkVertex(v)];
    mirrored.x = -mirrored.x;
    EXPECT_LT(glm::length(faces->surface.vertexOffsetCanonical[v] - mirrored), 1e-3f) << v;
  }
  std::printf("bones-estimated performer: %d of %d vertices moved onto the analytic body\n", moved,
              kTrunkVertexCount);
  EXPECT_GT(moved, kTrunkVertexCount / 2);
  EXPECT_EQ(faces->surface.capsuleRadius, rays->surface.capsuleRadius);
}

}  // namespace
}  // namespace egomap
