// Calibration of the body surface: from Table 1 measurements, from bones, from a skinned mesh.
#include "engine/calibration.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "egomap/character.h"
#include "egomap/generator.h"
#include "engine/geometry.h"
#include "egomap/io.h"
#include "test_util.h"
#include "tpose_character.h"

namespace egomap {
namespace {

int V(const char* name) { return FindTrunkVertex(name); }

PosedSurface PoseRest(const Character& c, const BodySurfaceCalibration& cal) {
  PosedSurface posed;
  PoseBodySurface(cal, c.restPose, &posed);
  return posed;
}

// Front-to-back depth at the navel, along the body's forward.
float BellyDepth(const Character& c, const BodySurfaceCalibration& cal) {
  const PosedSurface posed = PoseRest(c, cal);
  return glm::dot(posed.verticesWorld[V("navel")] - posed.verticesWorld[V("lowerBack")],
                  c.forwardWorld);
}

// Appendix Table 1 (cm): height, arm length, UAR, LAR, leg length, ULR, LLR, BT.
BodyMeasurements Table1(float h, float al, float uar, float lar, float ll, float ulr, float llr,
                        float bt) {
  BodyMeasurements m;
  m.height = h / 100;
  m.armLength = al / 100;
  m.upperArmRadius = uar / 100;
  m.lowerArmRadius = lar / 100;
  m.legLength = ll / 100;
  m.upperLegRadius = ulr / 100;
  m.lowerLegRadius = llr / 100;
  m.bellyThickness = bt / 100;
  return m;
}

// The T-pose adult scaled to a height, feet on the floor.
Character ScaledCharacter(float height) {
  Character c = test::TPoseCharacter();
  const float k = height / c.height;
  for (auto& p : c.restPose.positionWorld) p *= k;
  c.height = height;
  return c;
}

TEST(CalibrationMeasurements, ReproducesTable1RadiiAndBelly) {
  const BodyMeasurements table1[] = {
      Table1(120, 38, 5, 4, 48, 6, 5, 17),  // child
      Table1(152, 42, 3, 2, 66, 5, 2, 27),  // alien
      Table1(168, 51, 5, 4, 80, 8, 4, 16),  // woman
  };
  for (const BodyMeasurements& m : table1) {
    const Character c = ScaledCharacter(m.height);
    Expected<BodySurfaceCalibration> cal = CalibrateFromMeasurements(c, m);
    ASSERT_OK(cal);
    EXPECT_EQ(cal->source, "measurements");
    const float expected[kLimbSegmentCount] = {m.upperArmRadius, m.lowerArmRadius, m.upperArmRadius,
                                               m.lowerArmRadius, m.upperLegRadius, m.lowerLegRadius,
                                               m.upperLegRadius, m.lowerLegRadius};
    for (int s = 0; s < kLimbSegmentCount; ++s) EXPECT_EQ(cal->capsuleRadius[s], expected[s]);
    EXPECT_NEAR(BellyDepth(c, *cal), m.bellyThickness, 1e-5f);
    // The shoulder tops sit one upper-arm radius above the upperArm joints.
    const PosedSurface posed = PoseRest(c, *cal);
    EXPECT_NEAR(posed.verticesWorld[V("leftShoulder")].y -
                    c.restPose.positionWorld[Index(HumanBone::kLeftUpperArm)].y,
                m.upperArmRadius, 1e-5f);
    // The top of the head is at the character's height.
    EXPECT_NEAR(posed.verticesWorld[V("headTop")].y, m.height, 1e-4f);
    EXPECT_TRUE(cal->warnings.empty());
  }
}

TEST(CalibrationMeasurements, OptionalMeasurementsAreUsed) {
  const Character c = test::TPoseCharacter();
  BodyMeasurements m;
  m.height = c.height;
  m.bellyWidth = 0.4f;
  m.chestThickness = 0.3f;
  m.headSize = 0.25f;
  Expected<BodySurfaceCalibration> cal = CalibrateFromMeasurements(c, m);
  ASSERT_OK(cal);
  const PosedSurface posed = PoseRest(c, *cal);
  // Chest depth and head size as given; the belly's left/right vertices lie on the 0.4 m ellipse.
  EXPECT_NEAR(posed.verticesWorld[V("sternum")].z - posed.verticesWorld[V("upperBack")].z, 0.3f,
              1e-5f);
  EXPECT_NEAR(posed.verticesWorld[V("headTop")].y - posed.verticesWorld[V("leftEar")].y, 0.125f,
              1e-4f);
  const glm::vec3 side = posed.verticesWorld[V("leftBellyFront")];
  const float a = 0.2f, b = 0.5f * m.bellyThickness, shift = 0.1f * m.bellyThickness;
  EXPECT_NEAR(side.x * side.x / (a * a) + (side.z - shift) * (side.z - shift) / (b * b), 1.0f,
              1e-4f);
}

TEST(CalibrationMeasurements, BadMeasurementsAndCharactersAreErrors) {
  const Character c = test::TPoseCharacter();
  BodyMeasurements m;
  m.lowerLegRadius = 0.0f;
  Expected<BodySurfaceCalibration> cal = CalibrateFromMeasurements(c, m);
  EXPECT_FALSE(cal.ok());
  EXPECT_NE(cal.message().find("lowerLegRadius must be a positive number"), std::string::npos)
      << cal.message();
  m = BodyMeasurements();
  m.bellyThickness = std::nanf("");
  EXPECT_FALSE(CalibrateFromMeasurements(c, m).ok());
  m = BodyMeasurements();
  m.headSize = -1.0f;
  EXPECT_NE(CalibrateFromMeasurements(c, m).message().find("headSize"), std::string::npos);
  // Shoulders below the hips.
  Character upsideDown = c;
  for (auto& p : upsideDown.restPose.positionWorld) p.y = -p.y;
  cal = CalibrateFromMeasurements(upsideDown, BodyMeasurements());
  EXPECT_FALSE(cal.ok());
  EXPECT_NE(cal.message().find("not above"), std::string::npos) << cal.message();
  Character broken = c;
  broken.restPose.positionWorld[Index(HumanBone::kChest)].x = std::nanf("");
  cal = CalibrateFromMeasurements(broken, BodyMeasurements());
  EXPECT_NE(cal.message().find("chest is not finite"), std::string::npos) << cal.message();
}

TEST(CalibrationBones, RadiiAreTable1WomanRatiosOfHeight) {
  const Character c = ScaledCharacter(1.2f);
  Expected<BodySurfaceCalibration> cal = CalibrateFromBones(c);
  ASSERT_OK(cal);
  EXPECT_EQ(cal->source, "bones");
  EXPECT_NEAR(cal->capsuleRadius[Index(LimbSegment::kLeftUpperArm)], 1.2f * 5 / 168, 1e-6f);
  EXPECT_NEAR(cal->capsuleRadius[Index(LimbSegment::kRightLowerArm)], 1.2f * 4 / 168, 1e-6f);
  EXPECT_NEAR(cal->capsuleRadius[Index(LimbSegment::kLeftUpperLeg)], 1.2f * 8 / 168, 1e-6f);
  EXPECT_NEAR(cal->capsuleRadius[Index(LimbSegment::kRightLowerLeg)], 1.2f * 4 / 168, 1e-6f);
  EXPECT_NEAR(BellyDepth(c, *cal), 1.2f * 16 / 168, 1e-5f);
  Character flat = c;
  flat.height = 0.0f;
  EXPECT_FALSE(CalibrateFromBones(flat).ok());
}

TEST(CalibrationSkin, SyntheticBodyGivesItsRadiiAndDepth) {
  const Character c = test::TPoseCharacter();
  test::SyntheticSkinOptions o;
  o.upperArmRadius = 0.05f;
  o.lowerArmRadius = 0.03f;
  o.upperLegRadius = 0.08f;
  o.lowerLegRadius = 0.045f;
  o.bellyHalfDepth = 0.13f;
  const Asset asset = test::SyntheticSkinnedAsset(c, o);
  Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(c, asset);
  ASSERT_OK(cal);
  EXPECT_EQ(cal->source, "skin");
  for (const std::string& w : cal->warnings) ADD_FAILURE() << w;
  const float expected[kLimbSegmentCount] = {0.05f, 0.03f,  0.05f, 0.03f,
                                             0.08f, 0.045f, 0.08f, 0.045f};
  // Tube vertices are exactly at the radius.
  for (int s = 0; s < kLimbSegmentCount; ++s)
    EXPECT_NEAR(cal->capsuleRadius[s], expected[s], 1e-4f)
        << LimbSegmentName(static_cast<LimbSegment>(s));
  EXPECT_NEAR(BellyDepth(c, *cal), 0.26f, 0.005f);
  const PosedSurface posed = PoseRest(c, *cal);
  // Trunk side vertices on the 0.16 x 0.13 elliptic cylinder, shoulder tops on the arm tubes,
  // the head vertices on the ellipsoid (centre (0, 1.66, 0.01), semi-axes 0.078, 0.095, 0.097).
  for (const char* name : {"leftBellyFront", "rightChestBack", "leftHip", "sternum"}) {
    const glm::vec3 p = posed.verticesWorld[V(name)];
    EXPECT_NEAR(p.x * p.x / (0.16f * 0.16f) + p.z * p.z / (0.13f * 0.13f), 1.0f, 0.03f) << name;
  }
  EXPECT_NEAR(posed.verticesWorld[V("leftShoulder")].y, 1.45f + 0.05f, 1e-3f);
  EXPECT_NEAR(posed.verticesWorld[V("rightShoulder")].y, 1.45f + 0.05f, 1e-3f);
  for (const char* name :
       {"chin", "mouth", "forehead", "headTop", "backHead", "leftEar", "rightCheek"}) {
    const glm::vec3 p = posed.verticesWorld[V(name)] - glm::vec3(0, 1.66f, 0.01f);
    const float e = p.x * p.x / (0.078f * 0.078f) + p.y * p.y / (0.095f * 0.095f) +
                    p.z * p.z / (0.097f * 0.097f);
    EXPECT_NEAR(e, 1.0f, 0.03f) << name;
  }
  EXPECT_NEAR(posed.verticesWorld[V("headTop")].y, 1.755f, 2e-3f);
  const glm::vec3 neck = posed.verticesWorld[V("leftNeck")];
  EXPECT_NEAR(glm::length(glm::vec2(neck.x, neck.z)), 0.06f, 2e-3f);
}

TEST(CalibrationSkin, MissingSkinFallsBackWithWarnings) {
  const Character c = test::TPoseCharacter();
  test::SyntheticSkinOptions o;
  o.withArms = false;
  const Asset asset = test::SyntheticSkinnedAsset(c, o);
  Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(c, asset);
  ASSERT_OK(cal);
  // Arm radii from the height ratios, and a warning for each.
  EXPECT_NEAR(cal->capsuleRadius[Index(LimbSegment::kLeftUpperArm)], c.height * 5 / 168, 1e-6f);
  int armWarnings = 0;
  for (const std::string& w : cal->warnings)
    armWarnings += w.find("Arm: only 0") != std::string::npos;
  EXPECT_EQ(armWarnings, 4);
  // The shoulder rays miss (no arm skin above the joints): estimated, and said so.
  bool shoulderWarned = false;
  for (const std::string& w : cal->warnings)
    shoulderWarned = shoulderWarned || w.find("trunk vertex leftShoulder") != std::string::npos;
  EXPECT_TRUE(shoulderWarned);
  EXPECT_NEAR(BellyDepth(c, *cal), 0.22f, 0.005f);
}

TEST(CalibrationSkin, NoSkinIsAnError) {
  const Character c = test::TPoseCharacter();
  Asset asset = test::SyntheticSkinnedAsset(c);
  asset.meshes[0].skin = -1;
  Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(c, asset);
  EXPECT_FALSE(cal.ok());
  EXPECT_NE(cal.message().find("no skinned vertex"), std::string::npos) << cal.message();
  Asset mismatched = test::SyntheticSkinnedAsset(c);
  mismatched.skeleton.names.pop_back();
  mismatched.skeleton.parents.pop_back();
  EXPECT_FALSE(CalibrateFromSkin(c, mismatched).ok());
  // Malformed weights are ignored with a warning, not read out of bounds.
  Asset malformed = test::SyntheticSkinnedAsset(c);
  malformed.meshes[0].weights.pop_back();
  cal = CalibrateFromSkin(c, malformed);
  EXPECT_FALSE(cal.ok());
}

// The calibration stage on a rig: the first source it has wins, as BuildCharacter documents.
TEST(CalibrationStage, PicksTheFirstSourceItHas) {
  const Character c = test::TPoseCharacter();
  const CharacterRig& rig = c;
  const Asset asset = test::SyntheticSkinnedAsset(c);
  CalibrateBodySurface stage;
  stage.rig = &rig;
  stage.skin = &asset;
  Expected<BodySurfaceCalibration> fromStage = stage.Run();
  Expected<BodySurfaceCalibration> fromSkin = CalibrateFromSkin(rig, asset);
  ASSERT_OK(fromStage);
  ASSERT_OK(fromSkin);
  EXPECT_EQ(fromStage->source, "skin");
  EXPECT_EQ(fromStage->capsuleRadius, fromSkin->capsuleRadius);
  EXPECT_EQ(fromStage->vertexOffsetCanonical, fromSkin->vertexOffsetCanonical);

  // A skin with no skinned vertex: the measurements, else the bones.
  Asset unskinned = asset;
  unskinned.meshes[0].skin = -1;
  stage.skin = &unskinned;
  const BodyMeasurements m = Table1(168, 70, 5, 4, 85, 8, 6, 22);
  stage.measurements = &m;
  fromStage = stage.Run();
  ASSERT_OK(fromStage);
  EXPECT_EQ(fromStage->source, "measurements");
  EXPECT_EQ(fromStage->capsuleRadius, CalibrateFromMeasurements(rig, m)->capsuleRadius);
  stage.measurements = nullptr;
  fromStage = stage.Run();
  ASSERT_OK(fromStage);
  EXPECT_EQ(fromStage->source, "bones");
  EXPECT_EQ(fromStage->capsuleRadius, CalibrateFromBones(rig)->capsuleRadius);

  // A calibration given whole wins over the skin and is marked as from a file.
  BodySurfaceCalibration given = *fromSkin;
  given.capsuleRadius.fill(0.0375f);
  stage.skin = &asset;
  stage.calibration = &given;
  fromStage = stage.Run();
  ASSERT_OK(fromStage);
  EXPECT_EQ(fromStage->source, "file");
  EXPECT_EQ(fromStage->capsuleRadius, given.capsuleRadius);
}

TEST(CalibrationStage, ValidateListsEveryFailure) {
  CalibrateBodySurface stage;
  Status none = stage.Validate();
  EXPECT_EQ(none.message(), "calibration: no rig");
  const Character c = test::TPoseCharacter();
  Asset mismatched = test::SyntheticSkinnedAsset(c);
  mismatched.skeleton.names.pop_back();
  mismatched.skeleton.parents.pop_back();
  const SurfacePoints points;
  stage.rig = &c;
  stage.skin = &mismatched;
  stage.surfacePoints = &points;
  stage.metresPerUnit = 0.0f;
  Status both = stage.Validate();
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.message().find("the skin's file has " + std::to_string(c.skeleton.jointCount() - 1) +
                                " joints, the rig " + std::to_string(c.skeleton.jointCount())),
            std::string::npos)
      << both.message();
  EXPECT_NE(both.message().find("metres per unit must be positive"), std::string::npos)
      << both.message();
  EXPECT_FALSE(stage.Run().ok());
}

// BuildCharacter is the rig, then the stage on it: the two halves give the same character.
TEST(CalibrationStage, BuildCharacterIsTheRigThenItsCalibration) {
  const std::string path = test::SourcePath("assets/characters/child.glb");
  std::vector<uint8_t> bytes = test::ReadBytes(path);
  if (bytes.empty()) GTEST_SKIP() << "shipped assets not generated";
  Expected<Asset> asset = LoadAsset(bytes);
  ASSERT_OK(asset);
  Expected<Character> whole = BuildCharacter(*asset);
  Expected<CharacterRig> rig = BuildCharacterRig(*asset);
  ASSERT_OK(whole);
  ASSERT_OK(rig);
  EXPECT_EQ(rig->height, whole->height);
  EXPECT_EQ(rig->floorY, whole->floorY);
  EXPECT_EQ(rig->resolvedJoint, whole->resolvedJoint);
  CalibrateBodySurface stage;
  stage.rig = &*rig;
  stage.skin = &*asset;
  Expected<BodySurfaceCalibration> surface = stage.Run();
  ASSERT_OK(surface);
  EXPECT_EQ(surface->source, "skin");
  EXPECT_EQ(surface->capsuleRadius, whole->surface.capsuleRadius);
  EXPECT_EQ(surface->vertexOffsetCanonical, whole->surface.vertexOffsetCanonical);
}

// The generated characters are built from their measurements: the automatic skin
// calibration must give them back (radii and belly depth within 10 %, the bound).
TEST(CalibrationSkin, GeneratedCharactersGiveBackTheirMeasurements) {
  const std::vector<ShippedCharacter> shipped = ShippedCharacters();
  ASSERT_FALSE(shipped.empty());
  for (const ShippedCharacter& sc : shipped) {
    SCOPED_TRACE(sc.name);
    Expected<Asset> asset = GenerateCharacter(sc.measurements, GeneratorOptions{sc.name});
    ASSERT_OK(asset);
    Expected<Character> c = BuildCharacter(*asset);
    ASSERT_OK(c);
    Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(*c, *asset);
    ASSERT_OK(cal);
    for (const std::string& w : cal->warnings) ADD_FAILURE() << w;
    const BodyMeasurements& m = sc.measurements;
    const float expected[kLimbSegmentCount] = {m.upperArmRadius, m.lowerArmRadius, m.upperArmRadius,
                                               m.lowerArmRadius, m.upperLegRadius, m.lowerLegRadius,
                                               m.upperLegRadius, m.lowerLegRadius};
    for (int s = 0; s < kLimbSegmentCount; ++s)
      EXPECT_NEAR(cal->capsuleRadius[s], expected[s], 0.1f * expected[s])
          << LimbSegmentName(static_cast<LimbSegment>(s));
    EXPECT_NEAR(BellyDepth(*c, *cal), m.bellyThickness, 0.1f * m.bellyThickness);
    // The face: the mouth is in front of the head and below the top, above the chin.
    const PosedSurface posed = PoseRest(*c, *cal);
    const glm::vec3 head = c->restPose.positionWorld[Index(HumanBone::kHead)];
    EXPECT_GT(glm::dot(posed.verticesWorld[V("mouth")] - head, c->forwardWorld), 0.0f);
    EXPECT_GT(posed.verticesWorld[V("mouth")].y, posed.verticesWorld[V("chin")].y);
    EXPECT_NEAR(posed.verticesWorld[V("headTop")].y, c->floorY + c->height, 0.02f * c->height);
    // Hand over the mouth: 3 cm in front of it, the nearest element is a face triangle around
    // the mouth, facing forward.
    const MeshDistance toMouth =
        SignedDistanceToTrunk(posed.verticesWorld[V("mouth")] + 0.03f * c->forwardWorld, posed);
    ASSERT_GE(toMouth.triangle, 0);
    const auto& face = GetTrunkTopology().triangles[toMouth.triangle];
    EXPECT_TRUE(face[0] == V("mouth") || face[1] == V("mouth") || face[2] == V("mouth"));
    EXPECT_GT(glm::dot(posed.triangles[toMouth.triangle].normalWorld, c->forwardWorld), 0.5f);
    // Every triangle faces away from the centre of the part its anchor carries (trunk: the
    // belly's centre; neck: the neck ring's; head: between the ears), whatever the proportions.
    const glm::vec3 bellyCentre =
        0.5f * (posed.verticesWorld[V("navel")] + posed.verticesWorld[V("lowerBack")]);
    const glm::vec3 neckCentre =
        0.5f * (posed.verticesWorld[V("throat")] + posed.verticesWorld[V("nape")]);
    const glm::vec3 headCentre =
        0.5f * (posed.verticesWorld[V("leftEar")] + posed.verticesWorld[V("rightEar")]);
    for (int t = 0; t < kTrunkTriangleCount; ++t) {
      const SurfaceTriangle& tri = posed.triangles[t];
      const glm::vec3 centroid = (tri.aWorld + tri.bWorld + tri.cWorld) / 3.0f;
      const HumanBone anchor = GetTrunkTopology().triangleAnchor[t];
      const glm::vec3 centre = anchor == HumanBone::kHead   ? headCentre
                               : anchor == HumanBone::kNeck ? neckCentre
                                                            : bellyCentre;
      const glm::vec3 out = centroid - centre;
      EXPECT_GT(tri.area, 0.0f) << t;
      EXPECT_GT(glm::dot(tri.normalWorld, out), 0.0f) << "triangle " << t;
    }
  }
}

// The same on the shipped files (assets/characters/*.glb), read back through the glTF loader.
TEST(CalibrationSkin, ShippedCharacterFilesGiveBackTheirMeasurements) {
  int checked = 0;
  for (const ShippedCharacter& sc : ShippedCharacters()) {
    const std::vector<uint8_t> bytes =
        test::ReadBytes(test::SourcePath("assets/characters/" + sc.name + ".glb"));
    if (bytes.empty()) continue;
    SCOPED_TRACE(sc.name);
    ++checked;
    Expected<Asset> asset = LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()));
    ASSERT_OK(asset);
    Expected<Character> c = BuildCharacter(*asset);
    ASSERT_OK(c);
    Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(*c, *asset);
    ASSERT_OK(cal);
    const BodyMeasurements& m = sc.measurements;
    const float expected[kLimbSegmentCount] = {m.upperArmRadius, m.lowerArmRadius, m.upperArmRadius,
                                               m.lowerArmRadius, m.upperLegRadius, m.lowerLegRadius,
                                               m.upperLegRadius, m.lowerLegRadius};
    for (int s = 0; s < kLimbSegmentCount; ++s)
      EXPECT_NEAR(cal->capsuleRadius[s], expected[s], 0.1f * expected[s])
          << LimbSegmentName(static_cast<LimbSegment>(s));
    EXPECT_NEAR(BellyDepth(*c, *cal), m.bellyThickness, 0.1f * m.bellyThickness);
  }
  if (checked == 0) GTEST_SKIP() << "assets/characters/*.glb not generated yet";
}

// How far the trunk/head skin lies from the crude mesh: |signed distance| of every skin vertex
// whose dominant joint is a trunk/head bone, above the hips ring. Sorted.
std::vector<float> SkinToMeshDistances(const Character& c, const Asset& asset,
                                       const PosedSurface& posed) {
  std::vector<int> owner(c.skeleton.jointCount(), -1);
  for (int b = 0; b < kHumanBoneCount; ++b)
    if (c.humanoid.joint[b] >= 0) owner[c.humanoid.joint[b]] = b;
  for (int j = 0; j < c.skeleton.jointCount(); ++j)
    if (owner[j] < 0 && c.skeleton.parents[j] >= 0) owner[j] = owner[c.skeleton.parents[j]];
  const float bottom = glm::dot(posed.verticesWorld[V("hipFront")], c.upWorld);
  std::vector<float> out;
  for (const MeshPrimitive& m : asset.meshes) {
    if (m.skin < 0) continue;
    for (size_t v = 0; v < m.positions.size(); ++v) {
      int best = 0;
      for (int k = 1; k < 4; ++k)
        if (m.weights[v][k] > m.weights[v][best]) best = k;
      const int o = owner[asset.skins[m.skin].joints[m.jointIndices[v][best]]];
      if (o < 0 || o > Index(HumanBone::kHead)) continue;  // hips .. head
      if (glm::dot(m.positions[v], c.upWorld) < bottom) continue;
      out.push_back(std::fabs(SignedDistanceToTrunk(m.positions[v], posed).signedDistance));
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The crude mesh hugs the skin of the generated characters: its vertices are on the skin and
// its faces cut slightly inside, by 1 to 2 cm typically (docs/body-surface.md).
TEST(CalibrationSkin, CrudeMeshHugsTheGeneratedSkin) {
  for (const ShippedCharacter& sc : ShippedCharacters()) {
    SCOPED_TRACE(sc.name);
    Expected<Asset> asset = GenerateCharacter(sc.measurements, GeneratorOptions{sc.name});
    ASSERT_OK(asset);
    Expected<Character> c = BuildCharacter(*asset);
    ASSERT_OK(c);
    const std::vector<float> d = SkinToMeshDistances(*c, *asset, PoseRest(*c, c->surface));
    ASSERT_GT(d.size(), 100u);
    EXPECT_LT(d[d.size() / 2], 0.025f);
    EXPECT_LT(d[d.size() * 9 / 10], 0.06f);
  }
}

Expected<Character> LoadSharedCharacter(const std::string& file, Asset* assetOut) {
  const std::vector<uint8_t> bytes = test::ReadBytes(test::SharedData("characters/" + file));
  Expected<Asset> asset = LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()));
  if (!asset.ok()) return asset.status();
  *assetOut = *asset;
  return BuildCharacter(*asset);
}

// Third-party skinned characters: radii positive and plausible for their size, the trunk closed
// around the spine (belly depth positive), the face in front.
TEST(CalibrationSkin, ThirdPartyCharactersArePlausible) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* file : {"khronos_CesiumMan.glb", "quaternius_Wizard.glb"}) {
    SCOPED_TRACE(file);
    Asset asset;
    Expected<Character> c = LoadSharedCharacter(file, &asset);
    ASSERT_OK(c);
    Expected<BodySurfaceCalibration> cal = CalibrateFromSkin(*c, asset);
    ASSERT_OK(cal);
    for (int s = 0; s < kLimbSegmentCount; ++s) {
      // 0.01 to 0.2 m for a human-sized character, scaled with height for the 3 m Wizard.
      const float scale = std::max(1.0f, c->height / 1.75f);
      EXPECT_GT(cal->capsuleRadius[s], 0.01f * scale)
          << LimbSegmentName(static_cast<LimbSegment>(s));
      EXPECT_LT(cal->capsuleRadius[s], 0.2f * scale)
          << LimbSegmentName(static_cast<LimbSegment>(s));
    }
    // Left and right agree (both files are symmetric characters).
    for (LimbSegment s : {LimbSegment::kLeftUpperArm, LimbSegment::kLeftLowerArm,
                          LimbSegment::kLeftUpperLeg, LimbSegment::kLeftLowerLeg}) {
      const float l = cal->capsuleRadius[Index(s)];
      const float r = cal->capsuleRadius[Index(MirroredSegment(s))];
      EXPECT_NEAR(l, r, 0.1f * l) << LimbSegmentName(s);
    }
    const float depth = BellyDepth(*c, *cal);
    EXPECT_GT(depth, 0.05f * c->height);
    EXPECT_LT(depth, 0.4f * c->height);
    const PosedSurface posed = PoseRest(*c, *cal);
    const glm::vec3 head = c->restPose.positionWorld[Index(HumanBone::kHead)];
    EXPECT_GT(glm::dot(posed.verticesWorld[V("mouth")] - head, c->forwardWorld), 0.0f);
    // Closed and outward around the body: the belly's centre is inside the trunk mesh.
    const glm::vec3 belly =
        0.5f * (posed.verticesWorld[V("navel")] + posed.verticesWorld[V("lowerBack")]);
    EXPECT_NEAR(SignedDistanceToTrunk(belly, posed).windingNumber, 1.0f, 1e-3f);
  }
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

glm::vec3 VertexWorldAtRest(const Character& c, int v) {
  const HumanBone anchor = GetTrunkTopology().vertexAnchor[v];
  return c.restPose.positionWorld[Index(anchor)] +
         c.restPose.rotationWorld[Index(anchor)] * c.surface.vertexOffsetCanonical[v];
}

int VertexNamed(const char* name) {
  for (int v = 0; v < kTrunkVertexCount; ++v)
    if (std::string(GetTrunkTopology().vertexName[v]) == name) return v;
  return -1;
}

// The rltonoli format (SOURCES.md section 4): both performer files read, values as written.
TEST(SurfacePoints, BothPerformerFilesReadAsWritten) {
  if (!test::HaveSharedData()) GTEST_SKIP() << "no ../shared";
  Expected<SurfacePoints> txt = ParseSurfacePoints(test::ReadText(test::SharedData("calibration/rltonoli_source_surface.txt")));
  Expected<SurfacePoints> csv = ParseSurfacePoints(test::ReadText(test::SharedData("calibration/rltonoli_source_surface.csv")));
  ASSERT_TRUE(txt.ok()) << txt.message();
  ASSERT_TRUE(csv.ok()) << csv.message();
  const SurfacePoint& mouth = txt->entries[23];
  EXPECT_EQ(mouth.name, "mouth");
  EXPECT_EQ(mouth.joint, "Head");
  EXPECT_FALSE(mouth.limb);
  EXPECT_NEAR(mouth.offsetJoint.x, 0.91, 0.01);
  EXPECT_NEAR(mouth.offsetJoint.y, -1.01, 0.01);
  EXPECT_NEAR(mouth.offsetJoint.z, 11.29, 0.01);
  EXPECT_EQ(txt->entries[12].name, "foreRight");
  EXPECT_TRUE(txt->entries[12].limb);
  EXPECT_NEAR(txt->entries[12].radius, 53.598, 1e-3);  // the file's outlier
  EXPECT_NEAR(csv->entries[12].radius, 3.41, 0.01);
}

TEST(SurfacePoints, BadFilesNameTheLine) {
  const std::string good = "1,0,0,1,0,1,0,2,0,0,1,3,0,0,0,1\n";
  Expected<SurfacePoints> words = ParseSurfacePoints("chest\n");
  ASSERT_FALSE(words.ok());
  EXPECT_NE(words.message().find("line 1 (chestRight): not comma-separated numbers"),
            std::string::npos) << words.message();
  Expected<SurfacePoints> short3 = ParseSurfacePoints("1,2,3\n");
  ASSERT_FALSE(short3.ok());
  EXPECT_NE(short3.message().find("16 values"), std::string::npos) << short3.message();
  std::string six;
  for (int i = 0; i < 6; ++i) six += good;
  Expected<SurfacePoints> matrixForRadius = ParseSurfacePoints(six + good);
  ASSERT_FALSE(matrixForRadius.ok());
  EXPECT_NE(matrixForRadius.message().find("line 7 (thightRight): a limb line is one positive radius"),
            std::string::npos) << matrixForRadius.message();
  Expected<SurfacePoints> truncated = ParseSurfacePoints(six);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.message().find("6 entries, expected 31"), std::string::npos)
      << truncated.message();
  Expected<SurfacePoints> nan = ParseSurfacePoints("nan,0,0,1,0,1,0,2,0,0,1,3,0,0,0,1\n");
  ASSERT_FALSE(nan.ok());
}

// The performer's own points as a source calibration on its BVH: the measured radii (the smaller
// of each pair), and each named vertex a hand's thickness (3.5 cm) inside its touched point.
TEST(SurfacePoints, CalibrateTheBocaPerformerFromItsTouchedPoints) {
  if (!test::HaveSharedData()) GTEST_SKIP() << "no ../shared";
  Expected<Asset> asset =
      LoadAsset(test::ReadBytes(test::SharedData("motions/rltonoli_source_animation-boca.bvh")), {});
  ASSERT_TRUE(asset.ok()) << asset.message();
  Expected<SurfacePoints> points =
      ParseSurfacePoints(test::ReadText(test::SharedData("calibration/rltonoli_source_surface.txt")));
  ASSERT_TRUE(points.ok()) << points.message();
  CharacterOptions options;
  options.surfacePoints = &*points;
  Expected<Character> touched = BuildCharacter(*asset, options);
  ASSERT_TRUE(touched.ok()) << touched.message();
  Expected<Character> bones = BuildCharacter(*asset);
  ASSERT_TRUE(bones.ok()) << bones.message();
  EXPECT_EQ(touched->surface.source, "surface points");
  const auto& radius = touched->surface.capsuleRadius;
  EXPECT_NEAR(radius[Index(LimbSegment::kLeftLowerArm)], 0.0346f, 1e-4f);  // not the 53.6 cm outlier
  EXPECT_NEAR(radius[Index(LimbSegment::kRightLowerArm)], 0.0346f, 1e-4f);
  EXPECT_NEAR(radius[Index(LimbSegment::kLeftUpperArm)], 0.0408f, 1e-4f);
  EXPECT_NEAR(radius[Index(LimbSegment::kLeftUpperLeg)], 0.0848f, 1e-4f);
  EXPECT_NEAR(radius[Index(LimbSegment::kLeftLowerLeg)], 0.0426f, 1e-4f);
  const int head = touched->skeleton.FindJoint("Head");
  ASSERT_GE(head, 0);
  const glm::vec3 mouthPoint =
      glm::vec3(touched->restGlobal[head] * glm::vec4(points->entries[23].offsetJoint * 0.01f, 1.0f));
  const int mouth = VertexNamed("mouth");
  ASSERT_GE(mouth, 0);
  EXPECT_NEAR(glm::length(VertexWorldAtRest(*touched, mouth) - mouthPoint), 0.035f, 1e-4f);
  // The bones estimate is elsewhere (docs/body-surface.md: about 5 cm from the touched point).
  EXPECT_GT(glm::length(VertexWorldAtRest(*bones, mouth) - VertexWorldAtRest(*touched, mouth)),
            0.01f);
  // Vertices without a touched point keep the bones estimate.
  const int top = VertexNamed("headTop");
  EXPECT_LT(glm::length(VertexWorldAtRest(*bones, top) - VertexWorldAtRest(*touched, top)), 1e-6f);
  // A file whose joints the skeleton does not have is refused by name.
  SurfacePoints renamed = *points;
  renamed.entries[0].joint = "Spine9";
  options.surfacePoints = &renamed;
  Expected<Character> refused = BuildCharacter(*asset, options);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("chestRight rides on 'Spine9'"), std::string::npos)
      << refused.message();
}

}  // namespace
}  // namespace egomap
