// The rig entry point (rig.h): a Rig made from a loaded file builds the same Character as the file
// does, bit for bit, on every shipped character and the third-party ones in ../shared; bad rigs
// are refused with every problem named.
#include "egomap/rig.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "egomap/skin_contacts.h"
#include "test_util.h"

namespace egomap {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

template <class T>
bool SameBits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

template <class T>
bool SameBits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), sizeof(T) * a.size()) == 0);
}

// Every field of the two characters, floats compared by their bits; sourceIndex is the file's
// node numbering, which a rig does not have.
void ExpectSameCharacter(const Character& file, const Character& rig, const std::string& what) {
  EXPECT_EQ(file.name, rig.name) << what;
  EXPECT_EQ(file.skeleton.names, rig.skeleton.names) << what;
  EXPECT_EQ(file.skeleton.parents, rig.skeleton.parents) << what;
  EXPECT_TRUE(SameBits(file.skeleton.restLocal, rig.skeleton.restLocal)) << what;
  EXPECT_EQ(file.humanoid.joint, rig.humanoid.joint) << what;
  EXPECT_EQ(file.resolvedJoint, rig.resolvedJoint) << what;
  EXPECT_TRUE(SameBits(file.restLocal, rig.restLocal)) << what;
  EXPECT_TRUE(SameBits(file.restGlobal, rig.restGlobal)) << what;
  EXPECT_TRUE(SameBits(file.jointToCanonical, rig.jointToCanonical)) << what;
  EXPECT_TRUE(SameBits(file.restPose, rig.restPose)) << what;
  EXPECT_TRUE(SameBits(file.forwardWorld, rig.forwardWorld)) << what;
  EXPECT_EQ(file.height, rig.height) << what;
  EXPECT_EQ(file.hipsHeight, rig.hipsHeight) << what;
  EXPECT_EQ(file.floorY, rig.floorY) << what;
  EXPECT_EQ(file.floorFromSkin, rig.floorFromSkin) << what;
  EXPECT_TRUE(SameBits(file.segmentLength, rig.segmentLength)) << what;
  EXPECT_EQ(file.surface.source, rig.surface.source) << what;
  EXPECT_TRUE(SameBits(file.surface.capsuleRadius, rig.surface.capsuleRadius)) << what;
  EXPECT_TRUE(SameBits(file.surface.vertexOffsetCanonical, rig.surface.vertexOffsetCanonical))
      << what;
  EXPECT_EQ(file.surface.warnings, rig.surface.warnings) << what;
}

std::vector<std::string> Characters() {
  std::vector<std::string> paths;
  for (const char* name : {"performer", "child", "alien", "woman", "bighead", "longarms"}) {
    const std::string p = test::SourcePath(std::string("assets/characters/") + name + ".glb");
    if (Exists(p)) paths.push_back(p);
  }
  if (test::HaveSharedData()) {
    for (const char* name : {"characters/ipzaur_greenman.glb", "characters/khronos_CesiumMan.glb",
                             "characters/khronos_RiggedFigure.glb", "characters/quaternius_Robot.glb",
                             "characters/quaternius_Wizard.glb", "characters/stamenov_girl.glb",
                             "characters/valid_White_F_2_Busi.glb",
                             "characters/valid_White_M_2_Medi.glb",
                             "characters/vrmc_isBinary_Overrides.vrm",
                             "characters/rltonoli_target_skeleton.bvh"}) {
      const std::string p = test::SharedData(name);
      if (Exists(p)) paths.push_back(p);
    }
  }
  return paths;
}

TEST(Rig, FromALoadedFileBuildsTheSameCharacterAsTheFile) {
  const std::vector<std::string> paths = Characters();
  if (paths.empty()) GTEST_SKIP() << "no characters (assets not generated, no ../shared)";
  int skinned = 0, built = 0;
  for (const std::string& path : paths) {
    Expected<Asset> asset = LoadAsset(test::ReadBytes(path), {});
    // The WebAssembly build has no meshoptimizer: it refuses the two meshopt-compressed files.
    if (!asset.ok() && asset.message().find("cannot decode") != std::string::npos) continue;
    ASSERT_TRUE(asset.ok()) << path << ": " << asset.message();
    CharacterOptions options;
    options.name = "c";
    Expected<Character> fromFile = BuildCharacter(*asset, options);
    const Rig rig = RigFromAsset(*asset);
    Expected<Character> fromRig = BuildCharacter(rig, options);
    ASSERT_EQ(fromFile.ok(), fromRig.ok()) << path << ": " << fromFile.message() << " / "
                                           << fromRig.message();
    if (!fromFile.ok()) {
      EXPECT_EQ(fromFile.message(), fromRig.message()) << path;
      continue;
    }
    ++built;
    skinned += rig.skinned() ? 1 : 0;
    if (rig.skinned()) {
      EXPECT_EQ(fromRig->surface.source, "skin") << path;
    }
    ExpectSameCharacter(*fromFile, *fromRig, path);
    for (int j = 0; j < fromRig->skeleton.jointCount(); ++j)
      ASSERT_EQ(fromRig->skeleton.sourceIndex[j], j) << path;
  }
  EXPECT_GE(built, 1);
  EXPECT_GE(skinned, 1);
}

// The rig's one-skin Asset skins like the file (the skin contact metrics of a rig-built
// character, e.g. the page's): the same vertices at a pose away from the bind pose, which the
// inverse bind matrices must undo.
TEST(Rig, ItsAssetSkinsAsTheFileDoes) {
  const std::vector<std::string> paths = Characters();
  if (paths.empty()) GTEST_SKIP() << "no characters (assets not generated, no ../shared)";
  int compared = 0;
  for (const std::string& path : paths) {
    Expected<Asset> asset = LoadAsset(test::ReadBytes(path), {});
    if (!asset.ok()) continue;
    Expected<Character> character = BuildCharacter(*asset);
    if (!character.ok()) continue;
    const Rig rig = RigFromAsset(*asset);
    if (!rig.skinned()) continue;
    Expected<Asset> rigAsset = AssetFromRig(rig);
    ASSERT_TRUE(rigAsset.ok()) << path << ": " << rigAsset.message();
    Expected<SkinModel> fileSkin = BuildSkinModel(*asset, &*character);
    Expected<SkinModel> rigSkin = BuildSkinModel(*rigAsset, &*character);
    if (!fileSkin.ok()) continue;
    ASSERT_TRUE(rigSkin.ok()) << path << ": " << rigSkin.message();
    ASSERT_EQ(fileSkin->bindPosition.size(), rigSkin->bindPosition.size()) << path;
    // The rest with the left upper arm turned 60 degrees.
    std::vector<Transform> local = character->restLocal;
    const int arm = character->humanoid[HumanBone::kLeftUpperArm];
    local[arm].rotation = glm::angleAxis(1.05f, glm::vec3(0, 0, 1)) * local[arm].rotation;
    std::vector<glm::mat4> global(local.size());
    ASSERT_TRUE(ComputeGlobalMatrices(character->skeleton, local, global).ok());
    std::vector<glm::mat4> scratch;
    std::vector<glm::vec3> fromFile(fileSkin->bindPosition.size()), fromRig(fromFile.size());
    SkinPositions(*fileSkin, global, &scratch, &fromFile);
    SkinPositions(*rigSkin, global, &scratch, &fromRig);
    float worst = 0.0f;
    for (size_t v = 0; v < fromFile.size(); ++v)
      worst = std::max(worst, glm::length(fromFile[v] - fromRig[v]));
    EXPECT_LT(worst, 1e-4f * std::max(1.0f, character->height)) << path;
    ++compared;
  }
  EXPECT_GE(compared, 1);
}

// Unused influences (weight 0) that name no joint (-1, as the three.js adapter writes them) do
// not stop the skin metrics: the page measured nothing and threw every frame before.
TEST(Rig, UnusedInfluencesWithoutAJointStillSkin) {
  Expected<Asset> asset =
      LoadAsset(test::ReadBytes(test::SourcePath("assets/characters/child.glb")), {});
  ASSERT_TRUE(asset.ok()) << asset.message();
  Expected<Character> character = BuildCharacter(*asset);
  ASSERT_TRUE(character.ok()) << character.message();
  Rig rig = RigFromAsset(*asset);
  ASSERT_TRUE(rig.skinned());
  for (size_t v = 0; v < rig.skinJoints.size(); ++v) {
    rig.skinJoints[v][3] = -1;
    const glm::vec4 w = rig.skinWeights[v];
    const float kept = w.x + w.y + w.z;
    rig.skinWeights[v] = kept > 0.0f ? glm::vec4(w.x, w.y, w.z, 0.0f) / kept
                                     : glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
  }
  Expected<Asset> rigAsset = AssetFromRig(rig);
  ASSERT_TRUE(rigAsset.ok()) << rigAsset.message();
  Expected<SkinModel> skin = BuildSkinModel(*rigAsset, &*character);
  ASSERT_TRUE(skin.ok()) << skin.message();
  EXPECT_EQ(skin->bindPosition.size(), rig.skinPositions.size());
}

// A skeleton-only rig with measurements gets the measurement calibration, as a BVH does.
TEST(Rig, WithoutASkinCalibratesFromMeasurementsOrBones) {
  const std::string path = test::SourcePath("assets/characters/child.glb");
  if (!Exists(path)) GTEST_SKIP() << "shipped assets not generated";
  Expected<Asset> asset = LoadAsset(test::ReadBytes(path), {});
  ASSERT_TRUE(asset.ok());
  Rig rig = RigFromAsset(*asset);
  rig.skinPositions.clear();
  rig.skinJoints.clear();
  rig.skinWeights.clear();
  rig.skinTriangles.clear();
  Expected<Character> bones = BuildCharacter(rig, {});
  ASSERT_TRUE(bones.ok()) << bones.message();
  EXPECT_EQ(bones->surface.source, "bones");
}

TEST(Rig, BadRigsAreRefusedWithEveryProblemNamed) {
  Rig rig;
  EXPECT_EQ(BuildCharacter(rig, {}).message(), "rig: the rig has no joints");
  rig.names = {"root", "child"};
  rig.parents = {-1, 1};
  rig.restLocal.resize(1);
  rig.skinPositions = {glm::vec3(0), glm::vec3(1)};
  rig.skinJoints = {glm::ivec4(0, -1, -1, -1), glm::ivec4(2, -1, -1, -1)};
  rig.skinWeights = {glm::vec4(1, 0, 0, 0)};
  rig.skinTriangles = {0, 1, 5, 0};
  rig.skinBoundJoints = {3};
  const std::string message = BuildCharacter(rig, {}).message();
  for (const char* part : {"1 rest transforms for 2 joints", "joint 1 'child': parent 1 does not come before it",
                           "2 positions, 2 joint quadruples and 1 weight quadruples",
                           "4 indices is not a multiple of 3", "skin triangle index 2 is 5",
                           "skin vertex 1: joint index 2 is not a joint of the rig",
                           "skin bound joint 3 is not a joint of the rig"}) {
    EXPECT_NE(message.find(part), std::string::npos) << part << " not in: " << message;
  }
  rig = Rig();
  rig.names = {"root"};
  rig.parents = {-1};
  rig.restLocal.resize(1);
  rig.restLocal[0].translation.x = std::nanf("");
  EXPECT_NE(BuildCharacter(rig, {}).message().find("rest transform of joint 0 is not finite"),
            std::string::npos);
}

}  // namespace
}  // namespace egomap
