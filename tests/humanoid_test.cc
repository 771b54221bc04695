// Canonical humanoid and automatic bone mapping (core/src/humanoid.cc, docs/humanoid-mapping.md).
#include "egomap/humanoid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

// One joint of a synthetic skeleton: name, parent name ("" = root), rest offset from the parent.
struct J {
  std::string name;
  std::string parent;
  float x, y, z;
};

// Builds a Skeleton through RawSkeleton + BuildSkeleton, as the loaders do. Y up, facing +Z,
// so the character's left is +X.
Skeleton Make(const std::vector<J>& joints) {
  RawSkeleton raw;
  // Children are attached bottom-up so the RawJoint vectors never move after a pointer is taken.
  std::vector<RawJoint> flat(joints.size());
  std::vector<int> parent(joints.size(), -1);
  for (size_t i = 0; i < joints.size(); ++i) {
    flat[i].name = joints[i].name;
    flat[i].restLocal.translation = glm::vec3(joints[i].x, joints[i].y, joints[i].z);
    flat[i].sourceIndex = static_cast<int>(i);
    for (size_t k = 0; k < i; ++k)
      if (joints[k].name == joints[i].parent) parent[i] = static_cast<int>(k);
    if (!joints[i].parent.empty() && parent[i] < 0)
      ADD_FAILURE() << "test skeleton: parent '" << joints[i].parent << "' of '" << joints[i].name
                    << "' must come first";
  }
  for (size_t i = joints.size(); i-- > 0;) {
    if (parent[i] >= 0) {
      auto& siblings = flat[parent[i]].children;
      siblings.insert(siblings.begin(), std::move(flat[i]));
    }
  }
  for (size_t i = 0; i < joints.size(); ++i)
    if (parent[i] < 0) raw.roots.push_back(std::move(flat[i]));
  auto built = BuildSkeleton(raw);
  EXPECT_TRUE(built.ok()) << built.message();
  return *built;
}

// Mirrors the left-side joints: name substitution and x -> -x.
std::vector<J> Mirror(const std::vector<J>& left, const std::string& from, const std::string& to) {
  std::vector<J> out = left;
  for (J& j : out) {
    for (std::string* s : {&j.name, &j.parent}) {
      size_t at = s->find(from);
      if (at != std::string::npos) s->replace(at, from.size(), to);
    }
    j.x = -j.x;
  }
  return out;
}

std::vector<J> Concat(std::initializer_list<std::vector<J>> parts) {
  std::vector<J> out;
  for (const auto& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

using Expect = std::map<std::string, std::string>;  // canonical name -> joint name

// Every canonical bone maps to the expected joint; bones not listed are unmapped.
void ExpectMapping(const Skeleton& skeleton, const Expected<HumanoidMap>& map,
                   const Expect& expected) {
  ASSERT_TRUE(map.ok()) << map.message();
  for (int i = 0; i < kHumanBoneCount; ++i) {
    std::string bone = HumanBoneName(static_cast<HumanBone>(i));
    int j = map->joint[i];
    std::string got = j < 0 ? "(none)" : skeleton.names[j];
    auto it = expected.find(bone);
    EXPECT_EQ(got, it == expected.end() ? "(none)" : it->second) << "canonical bone " << bone;
  }
}

// Standard proportions in metres: hips at 1 m, legs 0.45 + 0.45, arms 0.28 + 0.25.
std::vector<J> VrmNames() {
  std::vector<J> trunk = {{"hips", "", 0, 1.0f, 0},
                          {"spine", "hips", 0, 0.1f, 0},
                          {"chest", "spine", 0, 0.15f, 0},
                          {"upperChest", "chest", 0, 0.15f, 0},
                          {"neck", "upperChest", 0, 0.12f, 0},
                          {"head", "neck", 0, 0.1f, 0}};
  std::vector<J> left = {{"leftShoulder", "upperChest", 0.05f, 0.1f, 0},
                         {"leftUpperArm", "leftShoulder", 0.1f, 0, 0},
                         {"leftLowerArm", "leftUpperArm", 0.28f, 0, 0},
                         {"leftHand", "leftLowerArm", 0.25f, 0, 0},
                         {"leftUpperLeg", "hips", 0.1f, -0.05f, 0},
                         {"leftLowerLeg", "leftUpperLeg", 0, -0.45f, 0},
                         {"leftFoot", "leftLowerLeg", 0, -0.45f, 0},
                         {"leftToes", "leftFoot", 0, -0.05f, 0.12f}};
  return Concat({trunk, left, Mirror(left, "left", "right")});
}

Expect AllVrm() {
  Expect e;
  for (int i = 0; i < kHumanBoneCount; ++i) {
    std::string n = HumanBoneName(static_cast<HumanBone>(i));
    e[n] = n;
  }
  return e;
}

TEST(HumanoidNames, RoundTripAndCaseInsensitive) {
  for (int i = 0; i < kHumanBoneCount; ++i) {
    HumanBone b = HumanBone::kCount;
    ASSERT_TRUE(ParseHumanBoneName(HumanBoneName(static_cast<HumanBone>(i)), &b));
    EXPECT_EQ(Index(b), i);
  }
  HumanBone b = HumanBone::kCount;
  EXPECT_TRUE(ParseHumanBoneName("LEFTUPPERARM", &b));
  EXPECT_EQ(b, HumanBone::kLeftUpperArm);
  EXPECT_TRUE(ParseHumanBoneName("upperchest", &b));
  EXPECT_EQ(b, HumanBone::kUpperChest);
  EXPECT_FALSE(ParseHumanBoneName("leftThumbProximal", &b));
  EXPECT_FALSE(ParseHumanBoneName("", &b));
  EXPECT_STREQ(HumanBoneName(HumanBone::kRightToes), "rightToes");
}

TEST(HumanoidNames, RequiredAndParents) {
  int optional = 0;
  for (int i = 0; i < kHumanBoneCount; ++i)
    optional += IsRequired(static_cast<HumanBone>(i)) ? 0 : 1;
  EXPECT_EQ(optional, 5);
  EXPECT_FALSE(IsRequired(HumanBone::kUpperChest));
  EXPECT_FALSE(IsRequired(HumanBone::kLeftShoulder));
  EXPECT_FALSE(IsRequired(HumanBone::kRightToes));
  EXPECT_TRUE(IsRequired(HumanBone::kChest));
  EXPECT_EQ(RequiredParent(HumanBone::kHips), HumanBone::kCount);
  EXPECT_EQ(RequiredParent(HumanBone::kNeck), HumanBone::kChest);
  EXPECT_EQ(RequiredParent(HumanBone::kUpperChest), HumanBone::kChest);
  EXPECT_EQ(RequiredParent(HumanBone::kLeftShoulder), HumanBone::kChest);
  EXPECT_EQ(RequiredParent(HumanBone::kRightUpperArm), HumanBone::kChest);
  EXPECT_EQ(RequiredParent(HumanBone::kRightHand), HumanBone::kRightLowerArm);
  EXPECT_EQ(RequiredParent(HumanBone::kLeftUpperLeg), HumanBone::kHips);
  EXPECT_EQ(RequiredParent(HumanBone::kLeftToes), HumanBone::kLeftFoot);
  // The required parent is always a required bone listed earlier: one forward pass suffices.
  for (int i = 1; i < kHumanBoneCount; ++i) {
    HumanBone p = RequiredParent(static_cast<HumanBone>(i));
    EXPECT_LT(Index(p), i);
    EXPECT_TRUE(IsRequired(p));
  }
}

TEST(HumanoidMap, MissingRequiredListsOnlyRequired) {
  HumanoidMap map;
  for (int i = 0; i < kHumanBoneCount; ++i) map.joint[i] = i;
  map[HumanBone::kUpperChest] = -1;
  map[HumanBone::kLeftLowerArm] = -1;
  map[HumanBone::kRightFoot] = -1;
  EXPECT_EQ(map.MissingRequired(), (std::vector<std::string>{"leftLowerArm", "rightFoot"}));
}

TEST(HumanoidMapping, VrmNames) {
  Skeleton s = Make(VrmNames());
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), AllVrm());
}

TEST(HumanoidMapping, VroidNames) {
  std::vector<J> trunk = {{"Root", "", 0, 0, 0},
                          {"J_Bip_C_Hips", "Root", 0, 1.0f, 0},
                          {"J_Bip_C_Spine", "J_Bip_C_Hips", 0, 0.1f, 0},
                          {"J_Bip_C_Chest", "J_Bip_C_Spine", 0, 0.15f, 0},
                          {"J_Bip_C_UpperChest", "J_Bip_C_Chest", 0, 0.15f, 0},
                          {"J_Bip_C_Neck", "J_Bip_C_UpperChest", 0, 0.12f, 0},
                          {"J_Bip_C_Head", "J_Bip_C_Neck", 0, 0.1f, 0}};
  std::vector<J> left = {{"J_Bip_L_Shoulder", "J_Bip_C_UpperChest", 0.05f, 0.1f, 0},
                         {"J_Bip_L_UpperArm", "J_Bip_L_Shoulder", 0.1f, 0, 0},
                         {"J_Bip_L_LowerArm", "J_Bip_L_UpperArm", 0.28f, 0, 0},
                         {"J_Bip_L_Hand", "J_Bip_L_LowerArm", 0.25f, 0, 0},
                         {"J_Bip_L_UpperLeg", "J_Bip_C_Hips", 0.1f, -0.05f, 0},
                         {"J_Bip_L_LowerLeg", "J_Bip_L_UpperLeg", 0, -0.45f, 0},
                         {"J_Bip_L_Foot", "J_Bip_L_LowerLeg", 0, -0.45f, 0},
                         {"J_Bip_L_ToeBase", "J_Bip_L_Foot", 0, -0.05f, 0.12f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, "_L_", "_R_")}));
  Expect e;
  for (const auto& [bone, name] : AllVrm()) {
    std::string n = name;
    std::string side = n.rfind("left", 0) == 0 ? "L" : n.rfind("right", 0) == 0 ? "R" : "C";
    if (side != "C") n = n.substr(side == "L" ? 4 : 5);
    n[0] = static_cast<char>(std::toupper(n[0]));
    if (n == "Toes") n = "ToeBase";
    e[bone] = "J_Bip_" + side + "_" + n;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

std::vector<J> MixamoNames(const std::string& p) {
  std::vector<J> trunk = {{p + "Hips", "", 0, 1.0f, 0},
                          {p + "Spine", p + "Hips", 0, 0.1f, 0},
                          {p + "Spine1", p + "Spine", 0, 0.15f, 0},
                          {p + "Spine2", p + "Spine1", 0, 0.15f, 0},
                          {p + "Neck", p + "Spine2", 0, 0.12f, 0},
                          {p + "Head", p + "Neck", 0, 0.1f, 0},
                          {p + "HeadTop_End", p + "Head", 0, 0.18f, 0}};
  std::vector<J> left = {{p + "LeftShoulder", p + "Spine2", 0.05f, 0.1f, 0},
                         {p + "LeftArm", p + "LeftShoulder", 0.1f, 0, 0},
                         {p + "LeftForeArm", p + "LeftArm", 0.28f, 0, 0},
                         {p + "LeftHand", p + "LeftForeArm", 0.25f, 0, 0},
                         {p + "LeftHandIndex1", p + "LeftHand", 0.08f, 0, 0},
                         {p + "LeftUpLeg", p + "Hips", 0.1f, -0.05f, 0},
                         {p + "LeftLeg", p + "LeftUpLeg", 0, -0.45f, 0},
                         {p + "LeftFoot", p + "LeftLeg", 0, -0.45f, 0},
                         {p + "LeftToeBase", p + "LeftFoot", 0, -0.05f, 0.12f},
                         {p + "LeftToe_End", p + "LeftToeBase", 0, 0, 0.05f}};
  return Concat({trunk, left, Mirror(left, "Left", "Right")});
}

Expect MixamoExpect(const std::string& p) {
  Expect e = {{"hips", "Hips"},         {"spine", "Spine"}, {"chest", "Spine1"},
              {"upperChest", "Spine2"}, {"neck", "Neck"},   {"head", "Head"}};
  for (std::string side : {"left", "right"}) {
    std::string s = side == "left" ? "Left" : "Right";
    e[side + "Shoulder"] = s + "Shoulder";
    e[side + "UpperArm"] = s + "Arm";
    e[side + "LowerArm"] = s + "ForeArm";
    e[side + "Hand"] = s + "Hand";
    e[side + "UpperLeg"] = s + "UpLeg";
    e[side + "LowerLeg"] = s + "Leg";
    e[side + "Foot"] = s + "Foot";
    e[side + "Toes"] = s + "ToeBase";
  }
  for (auto& [bone, name] : e) name = p + name;
  return e;
}

TEST(HumanoidMapping, MixamoWithAndWithoutPrefix) {
  for (std::string prefix :
       {"mixamorig:", "mixamorig1:", "", "Armature|", "mixamorig", "Character1_"}) {
    SCOPED_TRACE(prefix);
    Skeleton s = Make(MixamoNames(prefix));
    ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), MixamoExpect(prefix));
  }
}

TEST(HumanoidMapping, CmuBvhSkipsHipJointAndNeck1) {
  std::vector<J> trunk = {{"Hips", "", 0, 1.0f, 0},
                          {"LowerBack", "Hips", 0, 0, 0},
                          {"Spine", "LowerBack", 0, 0.12f, 0},
                          {"Spine1", "Spine", 0, 0.12f, 0},
                          {"Neck", "Spine1", 0, 0.1f, 0},
                          {"Neck1", "Neck", 0, 0.05f, 0},
                          {"Head", "Neck1", 0, 0.05f, 0}};
  std::vector<J> left = {{"LHipJoint", "Hips", 0, 0, 0},
                         {"LeftUpLeg", "LHipJoint", 0.1f, -0.05f, 0},
                         {"LeftLeg", "LeftUpLeg", 0, -0.45f, 0},
                         {"LeftFoot", "LeftLeg", 0, -0.45f, 0},
                         {"LeftToeBase", "LeftFoot", 0, -0.05f, 0.12f},
                         {"LeftShoulder", "Spine1", 0, 0, 0},
                         {"LeftArm", "LeftShoulder", 0.18f, 0.08f, 0},
                         {"LeftForeArm", "LeftArm", 0.28f, 0, 0},
                         {"LeftHand", "LeftForeArm", 0.25f, 0, 0},
                         {"LeftFingerBase", "LeftHand", 0.02f, 0, 0},
                         {"LThumb", "LeftHand", 0.02f, 0, 0.02f}};
  std::vector<J> right = Mirror(left, "Left", "Right");
  for (J& j : right) {
    if (j.name == "LHipJoint") j.name = "RHipJoint";
    if (j.parent == "LHipJoint") j.parent = "RHipJoint";
    if (j.name == "LThumb") j.name = "RThumb";
  }
  Skeleton s = Make(Concat({trunk, left, right}));
  Expect e = MixamoExpect("");
  e["spine"] = "LowerBack";
  e["chest"] = "Spine";
  e["upperChest"] = "Spine1";
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, ViconSpine3ForeFoot) {
  std::vector<J> trunk = {{"Hips", "", 0, 0.97f, 0},         {"Spine", "Hips", 0, 0.11f, 0},
                          {"Spine1", "Spine", 0, 0.11f, 0},  {"Spine2", "Spine1", 0, 0.11f, 0},
                          {"Spine3", "Spine2", 0, 0.11f, 0}, {"Neck", "Spine3", 0, 0.14f, 0},
                          {"Neck1", "Neck", 0, 0.05f, 0},    {"Head", "Neck1", 0, 0.05f, 0}};
  std::vector<J> left = {
      {"LeftShoulder", "Spine3", 0.05f, 0.1f, 0},  {"LeftArm", "LeftShoulder", 0.1f, 0, 0},
      {"LeftForeArm", "LeftArm", 0.28f, 0, 0},     {"LeftHand", "LeftForeArm", 0.25f, 0, 0},
      {"LeftHandMiddle1", "LeftHand", 0.1f, 0, 0}, {"LeftUpLeg", "Hips", 0.1f, 0, 0},
      {"LeftLeg", "LeftUpLeg", 0, -0.45f, 0},      {"LeftFoot", "LeftLeg", 0, -0.44f, 0},
      {"LeftForeFoot", "LeftFoot", 0, -0.04f, 0},  {"LeftToeBase", "LeftForeFoot", 0, 0, 0.17f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, "Left", "Right")}));
  Expect e = MixamoExpect("");
  e["chest"] = "Spine2";
  e["upperChest"] = "Spine3";
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, ReallusionCc3SkipsTwistAndShareBones) {
  std::vector<J> trunk = {{"CC_Base_BoneRoot", "", 0, 0, 0},
                          {"CC_Base_Hip", "CC_Base_BoneRoot", 0, 1.05f, 0},
                          {"CC_Base_Pelvis", "CC_Base_Hip", 0, 0, 0},
                          {"CC_Base_Waist", "CC_Base_Hip", 0, 0.08f, 0.01f},
                          {"CC_Base_Spine01", "CC_Base_Waist", 0, 0.05f, 0},
                          {"CC_Base_Spine02", "CC_Base_Spine01", 0, 0.15f, 0},
                          {"CC_Base_NeckTwist01", "CC_Base_Spine02", 0, 0.27f, 0},
                          {"CC_Base_NeckTwist02", "CC_Base_NeckTwist01", 0, 0.04f, 0},
                          {"CC_Base_Head", "CC_Base_NeckTwist02", 0, 0.04f, 0},
                          {"CC_Base_FacialBone", "CC_Base_Head", 0, 0, 0}};
  std::vector<J> left = {{"CC_Base_L_Thigh", "CC_Base_Pelvis", 0.1f, -0.02f, 0},
                         {"CC_Base_L_ThighTwist01", "CC_Base_L_Thigh", 0, 0, 0},
                         {"CC_Base_L_ThighTwist02", "CC_Base_L_ThighTwist01", 0, -0.24f, 0},
                         {"CC_Base_L_Calf", "CC_Base_L_Thigh", 0, -0.47f, 0},
                         {"CC_Base_L_CalfTwist01", "CC_Base_L_Calf", 0, 0, 0},
                         {"CC_Base_L_KneeShareBone", "CC_Base_L_Calf", 0, 0, 0},
                         {"CC_Base_L_Foot", "CC_Base_L_Calf", 0, -0.5f, 0},
                         {"CC_Base_L_ToeBaseShareBone", "CC_Base_L_Foot", 0, -0.05f, 0.13f},
                         {"CC_Base_L_ToeBase", "CC_Base_L_Foot", 0, -0.05f, 0.13f},
                         {"CC_Base_L_Clavicle", "CC_Base_Spine02", 0.05f, 0.21f, 0},
                         {"CC_Base_L_Upperarm", "CC_Base_L_Clavicle", 0.13f, 0, 0},
                         {"CC_Base_L_UpperarmTwist01", "CC_Base_L_Upperarm", 0, 0, 0},
                         {"CC_Base_L_UpperarmTwist02", "CC_Base_L_UpperarmTwist01", 0.13f, 0, 0},
                         {"CC_Base_L_Forearm", "CC_Base_L_Upperarm", 0.28f, 0, 0},
                         {"CC_Base_L_ForearmTwist01", "CC_Base_L_Forearm", 0, 0, 0},
                         {"CC_Base_L_ElbowShareBone", "CC_Base_L_Forearm", 0, 0, 0},
                         {"CC_Base_L_Hand", "CC_Base_L_Forearm", 0.26f, 0, 0}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, "_L_", "_R_")}));
  Expect e = {{"hips", "CC_Base_Hip"},         {"spine", "CC_Base_Waist"},
              {"chest", "CC_Base_Spine01"},    {"upperChest", "CC_Base_Spine02"},
              {"neck", "CC_Base_NeckTwist01"}, {"head", "CC_Base_Head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? "CC_Base_L_" : "CC_Base_R_";
    e[side + "Shoulder"] = p + "Clavicle";
    e[side + "UpperArm"] = p + "Upperarm";
    e[side + "LowerArm"] = p + "Forearm";
    e[side + "Hand"] = p + "Hand";
    e[side + "UpperLeg"] = p + "Thigh";
    e[side + "LowerLeg"] = p + "Calf";
    e[side + "Foot"] = p + "Foot";
    e[side + "Toes"] = p + "ToeBase";
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, MakeHumanFirstOfTwistPairs) {
  std::vector<J> trunk = {{"root", "", 0, 0.8f, 0},
                          {"spine05", "root", 0, 0.08f, 0},
                          {"spine04", "spine05", 0, 0.08f, 0},
                          {"spine03", "spine04", 0, 0.065f, 0},
                          {"spine02", "spine03", 0, 0.09f, 0},
                          {"spine01", "spine02", 0, 0.15f, 0},
                          {"neck01", "spine01", 0, 0.14f, 0},
                          {"neck02", "neck01", 0, 0.04f, 0},
                          {"neck03", "neck02", 0, 0.035f, 0},
                          {"head", "neck03", 0, 0.037f, 0},
                          {"jaw", "head", 0, -0.02f, 0.05f}};
  std::vector<J> left = {{"clavicle.L", "spine01", 0.02f, 0.07f, 0.016f},
                         {"shoulder01.L", "clavicle.L", 0.07f, 0, 0},
                         {"upperarm01.L", "shoulder01.L", 0.07f, 0, 0},
                         {"upperarm02.L", "upperarm01.L", 0.075f, 0, 0},
                         {"lowerarm01.L", "upperarm02.L", 0.15f, 0, 0},
                         {"lowerarm02.L", "lowerarm01.L", 0.1f, 0, 0},
                         {"wrist.L", "lowerarm02.L", 0.1f, 0, 0},
                         {"pelvis.L", "root", 0, 0.08f, 0},
                         {"upperleg01.L", "pelvis.L", 0.09f, -0.09f, 0},
                         {"upperleg02.L", "upperleg01.L", 0, -0.08f, 0},
                         {"lowerleg01.L", "upperleg02.L", 0, -0.28f, 0},
                         {"lowerleg02.L", "lowerleg01.L", 0, -0.18f, 0},
                         {"foot.L", "lowerleg02.L", 0, -0.18f, 0},
                         {"toe1-1.L", "foot.L", 0.02f, -0.04f, 0.12f},
                         {"toe2-1.L", "foot.L", 0.0f, -0.04f, 0.12f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, ".L", ".R")}));
  // The hips must carry the legs: MakeHuman's "root" (docs/humanoid-mapping.md).
  Expect e = {{"hips", "root"},          {"spine", "spine05"}, {"chest", "spine02"},
              {"upperChest", "spine01"}, {"neck", "neck01"},   {"head", "head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? ".L" : ".R";
    e[side + "Shoulder"] = "shoulder01" + p;
    e[side + "UpperArm"] = "upperarm01" + p;
    e[side + "LowerArm"] = "lowerarm01" + p;
    e[side + "Hand"] = "wrist" + p;
    e[side + "UpperLeg"] = "upperleg01" + p;
    e[side + "LowerLeg"] = "lowerleg01" + p;
    e[side + "Foot"] = "foot" + p;
    e[side + "Toes"] = "toe1-1" + p;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, BlenderRigifyNumberedSpine) {
  std::vector<J> trunk = {{"spine", "", 0, 1.0f, 0},
                          {"spine.001", "spine", 0, 0.12f, 0},
                          {"spine.002", "spine.001", 0, 0.12f, 0},
                          {"spine.003", "spine.002", 0, 0.15f, 0},
                          {"spine.004", "spine.003", 0, 0.12f, 0},
                          {"spine.005", "spine.004", 0, 0.05f, 0},
                          {"spine.006", "spine.005", 0, 0.05f, 0}};
  std::vector<J> left = {
      {"shoulder.L", "spine.003", 0.05f, 0.1f, 0}, {"upper_arm.L", "shoulder.L", 0.1f, 0, 0},
      {"forearm.L", "upper_arm.L", 0.28f, 0, 0},   {"hand.L", "forearm.L", 0.25f, 0, 0},
      {"thigh.L", "spine", 0.1f, -0.05f, 0},       {"shin.L", "thigh.L", 0, -0.45f, 0},
      {"foot.L", "shin.L", 0, -0.45f, 0},          {"toe.L", "foot.L", 0, -0.05f, 0.12f},
      {"heel.02.L", "shin.L", 0, -0.5f, -0.05f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, ".L", ".R")}));
  Expect e = {{"hips", "spine"},           {"spine", "spine.001"}, {"chest", "spine.002"},
              {"upperChest", "spine.003"}, {"neck", "spine.004"},  {"head", "spine.006"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? ".L" : ".R";
    e[side + "Shoulder"] = "shoulder" + p;
    e[side + "UpperArm"] = "upper_arm" + p;
    e[side + "LowerArm"] = "forearm" + p;
    e[side + "Hand"] = "hand" + p;
    e[side + "UpperLeg"] = "thigh" + p;
    e[side + "LowerLeg"] = "shin" + p;
    e[side + "Foot"] = "foot" + p;
    e[side + "Toes"] = "toe" + p;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, BlenderDefPrefixWithNamedNeck) {
  std::vector<J> trunk = {{"Armature", "", 0, 0, 0},
                          {"DEF-hips", "Armature", 0, 1.0f, 0},
                          {"DEF-spine", "DEF-hips", 0, 0.12f, 0},
                          {"DEF-chest", "DEF-spine", 0, 0.2f, 0},
                          {"DEF-neck", "DEF-chest", 0, 0.15f, 0},
                          {"DEF-head", "DEF-neck", 0, 0.1f, 0}};
  std::vector<J> left = {{"DEF-shoulder.L", "DEF-chest", 0.05f, 0.1f, 0},
                         {"DEF-upper_arm.L", "DEF-shoulder.L", 0.1f, 0, 0},
                         {"DEF-forearm.L", "DEF-upper_arm.L", 0.28f, 0, 0},
                         {"DEF-hand.L", "DEF-forearm.L", 0.25f, 0, 0},
                         {"DEF-thigh.L", "DEF-hips", 0.1f, -0.05f, 0},
                         {"DEF-shin.L", "DEF-thigh.L", 0, -0.45f, 0},
                         {"DEF-foot.L", "DEF-shin.L", 0, -0.45f, 0},
                         {"DEF-toe.L", "DEF-foot.L", 0, -0.05f, 0.12f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, ".L", ".R")}));
  Expect e = {{"hips", "DEF-hips"},
              {"spine", "DEF-spine"},
              {"chest", "DEF-chest"},
              {"neck", "DEF-neck"},
              {"head", "DEF-head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? ".L" : ".R";
    e[side + "Shoulder"] = "DEF-shoulder" + p;
    e[side + "UpperArm"] = "DEF-upper_arm" + p;
    e[side + "LowerArm"] = "DEF-forearm" + p;
    e[side + "Hand"] = "DEF-hand" + p;
    e[side + "UpperLeg"] = "DEF-thigh" + p;
    e[side + "LowerLeg"] = "DEF-shin" + p;
    e[side + "Foot"] = "DEF-foot" + p;
    e[side + "Toes"] = "DEF-toe" + p;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

// Quaternius: "Body" carries the legs and the "Hips" spine bone; the feet hang from the root
// (IK-driven) and pole targets are siblings.
TEST(HumanoidMapping, QuaterniusDetachedIkFeet) {
  std::vector<J> trunk = {{"Root", "", 0, 0, 0},
                          {"Body", "Root", 0, 1.12f, 0.07f},
                          {"Hips", "Body", 0, -0.1f, -0.1f},
                          {"Abdomen", "Hips", 0, 0.22f, 0},
                          {"Torso", "Abdomen", 0, 0.32f, 0},
                          {"Neck", "Torso", 0, 0.43f, 0},
                          {"Head", "Neck", 0, 0.13f, 0}};
  std::vector<J> left = {
      {"Shoulder.L", "Torso", 0.12f, 0.14f, 0},    {"UpperArm.L", "Shoulder.L", 0.1f, 0.02f, 0},
      {"LowerArm.L", "UpperArm.L", 0.3f, 0, 0},    {"Fist.L", "LowerArm.L", 0.3f, 0, 0},
      {"Fist1.L", "Fist.L", 0.1f, 0, 0},           {"Thumb1.L", "LowerArm.L", 0.3f, 0, 0.05f},
      {"UpperLeg.L", "Body", 0.2f, 0.02f, -0.09f}, {"LowerLeg.L", "UpperLeg.L", 0, -0.55f, 0.1f},
      {"Foot.L", "Root", 0.2f, 0.02f, -0.04f},     {"PoleTarget.L", "Root", 0.2f, 0.72f, 0.96f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, ".L", ".R")}));
  Expect e = {
      {"hips", "Body"}, {"spine", "Hips"}, {"chest", "Torso"}, {"neck", "Neck"}, {"head", "Head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? ".L" : ".R";
    e[side + "Shoulder"] = "Shoulder" + p;
    e[side + "UpperArm"] = "UpperArm" + p;
    e[side + "LowerArm"] = "LowerArm" + p;
    e[side + "Hand"] = "Fist" + p;
    e[side + "UpperLeg"] = "UpperLeg" + p;
    e[side + "LowerLeg"] = "LowerLeg" + p;
    e[side + "Foot"] = "Foot" + p;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, UnrealSkipsTwistAndIkBones) {
  std::vector<J> trunk = {{"root", "", 0, 0, 0},
                          {"pelvis", "root", 0, 1.0f, 0},
                          {"spine_01", "pelvis", 0, 0.1f, 0},
                          {"spine_02", "spine_01", 0, 0.15f, 0},
                          {"spine_03", "spine_02", 0, 0.15f, 0},
                          {"neck_01", "spine_03", 0, 0.12f, 0},
                          {"head", "neck_01", 0, 0.1f, 0},
                          {"ik_foot_root", "root", 0, 0, 0}};
  std::vector<J> left = {{"clavicle_l", "spine_03", 0.05f, 0.1f, 0},
                         {"upperarm_l", "clavicle_l", 0.1f, 0, 0},
                         {"upperarm_twist_01_l", "upperarm_l", 0.1f, 0, 0},
                         {"lowerarm_l", "upperarm_l", 0.28f, 0, 0},
                         {"lowerarm_twist_01_l", "lowerarm_l", 0.1f, 0, 0},
                         {"hand_l", "lowerarm_l", 0.25f, 0, 0},
                         {"thigh_l", "pelvis", 0.1f, -0.05f, 0},
                         {"thigh_twist_01_l", "thigh_l", 0, -0.2f, 0},
                         {"calf_l", "thigh_l", 0, -0.45f, 0},
                         {"calf_twist_01_l", "calf_l", 0, -0.2f, 0},
                         {"foot_l", "calf_l", 0, -0.45f, 0},
                         {"ball_l", "foot_l", 0, -0.05f, 0.12f},
                         {"ik_foot_l", "ik_foot_root", 0.1f, 0.05f, 0}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, "_l", "_r")}));
  Expect e = {{"hips", "pelvis"},         {"spine", "spine_01"}, {"chest", "spine_02"},
              {"upperChest", "spine_03"}, {"neck", "neck_01"},   {"head", "head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? "_l" : "_r";
    e[side + "Shoulder"] = "clavicle" + p;
    e[side + "UpperArm"] = "upperarm" + p;
    e[side + "LowerArm"] = "lowerarm" + p;
    e[side + "Hand"] = "hand" + p;
    e[side + "UpperLeg"] = "thigh" + p;
    e[side + "LowerLeg"] = "calf" + p;
    e[side + "Foot"] = "foot" + p;
    e[side + "Toes"] = "ball" + p;
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

// 3ds Max Biped: the thighs hang from "Bip01 Spine"; the hips are still "Bip01 Pelvis".
TEST(HumanoidMapping, BipedThighsOnSpine) {
  for (std::string bip : {"Bip01", "Bip001"}) {
    SCOPED_TRACE(bip);
    std::vector<J> trunk = {{bip, "", 0, 0, 0},
                            {bip + " Pelvis", bip, 0, 1.0f, 0},
                            {bip + " Spine", bip + " Pelvis", 0, 0.05f, 0},
                            {bip + " Spine1", bip + " Spine", 0, 0.15f, 0},
                            {bip + " Spine2", bip + " Spine1", 0, 0.15f, 0},
                            {bip + " Neck", bip + " Spine2", 0, 0.12f, 0},
                            {bip + " Head", bip + " Neck", 0, 0.1f, 0},
                            {bip + " HeadNub", bip + " Head", 0, 0.2f, 0}};
    std::vector<J> left = {{bip + " L Clavicle", bip + " Neck", 0.05f, -0.02f, 0},
                           {bip + " L UpperArm", bip + " L Clavicle", 0.1f, 0, 0},
                           {bip + " L Forearm", bip + " L UpperArm", 0.28f, 0, 0},
                           {bip + " L Hand", bip + " L Forearm", 0.25f, 0, 0},
                           {bip + " L Thigh", bip + " Spine", 0.1f, -0.1f, 0},
                           {bip + " L Calf", bip + " L Thigh", 0, -0.45f, 0},
                           {bip + " L Foot", bip + " L Calf", 0, -0.45f, 0},
                           {bip + " L Toe0", bip + " L Foot", 0, -0.05f, 0.12f},
                           {bip + " L Toe0Nub", bip + " L Toe0", 0, 0, 0.05f}};
    Skeleton s = Make(Concat({trunk, left, Mirror(left, " L ", " R ")}));
    // Biped hangs the clavicles on the neck, so the chest is found below the arms' branch.
    Expect e = {{"hips", bip + " Pelvis"},  {"spine", bip + " Spine"},
                {"chest", bip + " Spine1"}, {"upperChest", bip + " Spine2"},
                {"neck", bip + " Neck"},    {"head", bip + " Head"}};
    for (std::string side : {"left", "right"}) {
      std::string p = bip + (side == "left" ? " L " : " R ");
      e[side + "Shoulder"] = p + "Clavicle";
      e[side + "UpperArm"] = p + "UpperArm";
      e[side + "LowerArm"] = p + "Forearm";
      e[side + "Hand"] = p + "Hand";
      e[side + "UpperLeg"] = p + "Thigh";
      e[side + "LowerLeg"] = p + "Calf";
      e[side + "Foot"] = p + "Foot";
      e[side + "Toes"] = p + "Toe0";
    }
    ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
  }
}

// Khronos RiggedFigure (arm_joint_L_1..3, leg_joint_L_1,2,3,5) and CesiumMan (Skeleton_ prefix,
// arm numbers that run backwards: __4_, __3_, __2_; the right arm is _R, _R__2_, _R__3_).
TEST(HumanoidMapping, KhronosNumberedJoints) {
  for (bool cesium : {false, true}) {
    SCOPED_TRACE(cesium ? "CesiumMan" : "RiggedFigure");
    std::string p = cesium ? "Skeleton_" : "";
    std::vector<J> trunk = {{"Armature", "", 0, 0, 0},
                            {p + "torso_joint_1", "Armature", 0, 0.68f, 0},
                            {p + "torso_joint_2", p + "torso_joint_1", 0, 0.15f, 0},
                            {"torso_joint_3", p + "torso_joint_2", 0, 0.25f, 0},
                            {p + "neck_joint_1", "torso_joint_3", 0, 0.065f, 0},
                            {p + "neck_joint_2", p + "neck_joint_1", 0, 0.05f, 0}};
    std::vector<std::string> armL =
        cesium ? std::vector<std::string>{"Skeleton_arm_joint_L__4_", "Skeleton_arm_joint_L__3_",
                                          "Skeleton_arm_joint_L__2_"}
               : std::vector<std::string>{"arm_joint_L_1", "arm_joint_L_2", "arm_joint_L_3"};
    std::vector<std::string> armR =
        cesium ? std::vector<std::string>{"Skeleton_arm_joint_R", "Skeleton_arm_joint_R__2_",
                                          "Skeleton_arm_joint_R__3_"}
               : std::vector<std::string>{"arm_joint_R_1", "arm_joint_R_2", "arm_joint_R_3"};
    std::vector<J> arms = {
        {armL[0], "torso_joint_3", 0.09f, 0, 0}, {armL[1], armL[0], 0.22f, -0.1f, 0},
        {armL[2], armL[1], 0.15f, -0.09f, 0},    {armR[0], "torso_joint_3", -0.09f, 0, 0},
        {armR[1], armR[0], -0.22f, -0.1f, 0},    {armR[2], armR[1], -0.15f, -0.09f, 0}};
    std::vector<J> left = {{"leg_joint_L_1", p + "torso_joint_1", 0.07f, -0.06f, 0},
                           {"leg_joint_L_2", "leg_joint_L_1", 0, -0.26f, 0},
                           {"leg_joint_L_3", "leg_joint_L_2", 0, -0.27f, 0},
                           {"leg_joint_L_5", "leg_joint_L_3", 0, -0.06f, 0.03f}};
    Skeleton s = Make(Concat({trunk, arms, left, Mirror(left, "_L_", "_R_")}));
    Expect e = {
        {"hips", p + "torso_joint_1"}, {"spine", p + "torso_joint_2"}, {"chest", "torso_joint_3"},
        {"neck", p + "neck_joint_1"},  {"head", p + "neck_joint_2"},   {"leftUpperArm", armL[0]},
        {"leftLowerArm", armL[1]},     {"leftHand", armL[2]},          {"rightUpperArm", armR[0]},
        {"rightLowerArm", armR[1]},    {"rightHand", armR[2]}};
    for (std::string side : {"left", "right"}) {
      std::string q = side == "left" ? "_L_" : "_R_";
      e[side + "UpperLeg"] = "leg_joint" + q + "1";
      e[side + "LowerLeg"] = "leg_joint" + q + "2";
      e[side + "Foot"] = "leg_joint" + q + "3";
      e[side + "Toes"] = "leg_joint" + q + "5";
    }
    ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
    // Pinning the upper arm keeps the chain below it.
    UserMapping user;
    user.entries = {{"leftUpperArm", armL[0]}};
    ExpectMapping(s, MapHumanoid(s, nullptr, &user), e);
  }
}

TEST(HumanoidMapping, PlainDescriptiveNames) {
  std::vector<J> trunk = {{"Pelvis", "", 0, 1.0f, 0},
                          {"Spine", "Pelvis", 0, 0.15f, 0},
                          {"Chest", "Spine", 0, 0.2f, 0},
                          {"Neck", "Chest", 0, 0.15f, 0},
                          {"Head", "Neck", 0, 0.1f, 0}};
  std::vector<J> limbs = {{"Left Upper Arm", "Chest", 0.15f, 0.1f, 0},
                          {"Left Forearm", "Left Upper Arm", 0.28f, 0, 0},
                          {"Left Hand", "Left Forearm", 0.25f, 0, 0},
                          {"R_Shoulder", "Chest", -0.15f, 0.1f, 0},
                          {"r_elbow", "R_Shoulder", -0.28f, 0, 0},
                          {"RightWrist", "r_elbow", -0.25f, 0, 0},
                          {"left_thigh", "Pelvis", 0.1f, -0.05f, 0},
                          {"LeftKnee", "left_thigh", 0, -0.45f, 0},
                          {"left ankle", "LeftKnee", 0, -0.45f, 0},
                          {"r_hip", "Pelvis", -0.1f, -0.05f, 0},
                          {"RightKnee", "r_hip", 0, -0.45f, 0},
                          {"right_foot", "RightKnee", 0, -0.45f, 0},
                          {"right_toes", "right_foot", 0, -0.05f, 0.12f}};
  Skeleton s = Make(Concat({trunk, limbs}));
  Expect e = {{"hips", "Pelvis"},
              {"spine", "Spine"},
              {"chest", "Chest"},
              {"neck", "Neck"},
              {"head", "Head"},
              {"leftUpperArm", "Left Upper Arm"},
              {"leftLowerArm", "Left Forearm"},
              {"leftHand", "Left Hand"},
              {"rightUpperArm", "R_Shoulder"},
              {"rightLowerArm", "r_elbow"},
              {"rightHand", "RightWrist"},
              {"leftUpperLeg", "left_thigh"},
              {"leftLowerLeg", "LeftKnee"},
              {"leftFoot", "left ankle"},
              {"rightUpperLeg", "r_hip"},
              {"rightLowerLeg", "RightKnee"},
              {"rightFoot", "right_foot"},
              {"rightToes", "right_toes"}};
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, DazGenesisBendTwistPairs) {
  std::vector<J> trunk = {{"hip", "", 0, 1.0f, 0},
                          {"pelvis", "hip", 0, 0, 0},
                          {"abdomenLower", "hip", 0, 0.08f, 0},
                          {"abdomenUpper", "abdomenLower", 0, 0.08f, 0},
                          {"chestLower", "abdomenUpper", 0, 0.12f, 0},
                          {"chestUpper", "chestLower", 0, 0.1f, 0},
                          {"neckLower", "chestUpper", 0, 0.12f, 0},
                          {"neckUpper", "neckLower", 0, 0.05f, 0},
                          {"head", "neckUpper", 0, 0.06f, 0}};
  std::vector<J> left = {{"lCollar", "chestUpper", 0.05f, 0.08f, 0},
                         {"lShldrBend", "lCollar", 0.1f, 0, 0},
                         {"lShldrTwist", "lShldrBend", 0.14f, 0, 0},
                         {"lForearmBend", "lShldrTwist", 0.14f, 0, 0},
                         {"lForearmTwist", "lForearmBend", 0.12f, 0, 0},
                         {"lHand", "lForearmTwist", 0.13f, 0, 0},
                         {"lThighBend", "pelvis", 0.1f, -0.08f, 0},
                         {"lThighTwist", "lThighBend", 0, -0.2f, 0},
                         {"lShin", "lThighTwist", 0, -0.25f, 0},
                         {"lFoot", "lShin", 0, -0.42f, 0},
                         {"lToe", "lFoot", 0, -0.05f, 0.13f}};
  std::vector<J> right = left;  // Daz's side is the leading "l" / "r"
  for (J& j : right) {
    j.name[0] = 'r';
    if (j.parent[0] == 'l') j.parent[0] = 'r';
    j.x = -j.x;
  }
  Skeleton s = Make(Concat({trunk, left, right}));
  Expect e = {{"hips", "hip"},         {"spine", "abdomenLower"},
              {"chest", "chestLower"}, {"upperChest", "chestUpper"},
              {"neck", "neckLower"},   {"head", "head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? "l" : "r";
    e[side + "Shoulder"] = p + "Collar";
    e[side + "UpperArm"] = p + "ShldrBend";
    e[side + "LowerArm"] = p + "ForearmBend";
    e[side + "Hand"] = p + "Hand";
    e[side + "UpperLeg"] = p + "ThighBend";
    e[side + "LowerLeg"] = p + "Shin";
    e[side + "Foot"] = p + "Foot";
    e[side + "Toes"] = p + "Toe";
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, XsensVertebraeNames) {
  std::vector<J> trunk = {{"Pelvis", "", 0, 1.0f, 0},  {"L5", "Pelvis", 0, 0.1f, 0},
                          {"L3", "L5", 0, 0.1f, 0},    {"T12", "L3", 0, 0.1f, 0},
                          {"T8", "T12", 0, 0.1f, 0},   {"Neck", "T8", 0, 0.15f, 0},
                          {"Head", "Neck", 0, 0.1f, 0}};
  std::vector<J> left = {
      {"LeftShoulder", "T8", 0.05f, 0.1f, 0},       {"LeftUpperArm", "LeftShoulder", 0.1f, 0, 0},
      {"LeftForeArm", "LeftUpperArm", 0.28f, 0, 0}, {"LeftHand", "LeftForeArm", 0.25f, 0, 0},
      {"LeftUpperLeg", "Pelvis", 0.1f, -0.05f, 0},  {"LeftLowerLeg", "LeftUpperLeg", 0, -0.45f, 0},
      {"LeftFoot", "LeftLowerLeg", 0, -0.45f, 0},   {"LeftToe", "LeftFoot", 0, -0.05f, 0.12f}};
  Skeleton s = Make(Concat({trunk, left, Mirror(left, "Left", "Right")}));
  Expect e = {{"hips", "Pelvis"},   {"spine", "L5"},  {"chest", "T12"},
              {"upperChest", "T8"}, {"neck", "Neck"}, {"head", "Head"}};
  for (std::string side : {"left", "right"}) {
    std::string p = side == "left" ? "Left" : "Right";
    e[side + "Shoulder"] = p + "Shoulder";
    e[side + "UpperArm"] = p + "UpperArm";
    e[side + "LowerArm"] = p + "ForeArm";
    e[side + "Hand"] = p + "Hand";
    e[side + "UpperLeg"] = p + "UpperLeg";
    e[side + "LowerLeg"] = p + "LowerLeg";
    e[side + "Foot"] = p + "Foot";
    e[side + "Toes"] = p + "Toe";
  }
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), e);
}

TEST(HumanoidMapping, UnmappableNamesListEveryMissingBone) {
  Skeleton s = Make({{"Bone", "", 0, 1, 0},
                     {"Bone.001", "Bone", 0, 0.3f, 0},
                     {"Bone.002", "Bone.001", 0, 0.3f, 0}});
  auto map = MapHumanoid(s, nullptr, nullptr);
  ASSERT_FALSE(map.ok());
  std::string all;
  for (int i = 0; i < kHumanBoneCount; ++i) {
    HumanBone b = static_cast<HumanBone>(i);
    if (IsRequired(b)) all += std::string(all.empty() ? "" : ", ") + HumanBoneName(b);
  }
  EXPECT_EQ(map.message(), "not a humanoid: missing " + all);
}

TEST(HumanoidMapping, MissingElbowsAndKneesAreNamed) {
  // ipzaur_greenman-like: hands straight on the body, legs of one joint each.
  Skeleton s = Make({{"root", "", 0, 0.2f, 0},
                     {"body_low", "root", 0, 0.88f, 0},
                     {"body_up", "body_low", 0, 0.65f, 0},
                     {"socket_hat", "body_up", 0, 1.0f, 0},
                     {"hand_L", "body_low", 0.8f, 0.57f, 0},
                     {"hand_R", "body_low", -0.8f, 0.57f, 0},
                     {"hip_L", "root", 0.2f, 0.88f, 0},
                     {"leg_L", "hip_L", 0, -0.54f, 0},
                     {"hip_R", "root", -0.2f, 0.88f, 0},
                     {"leg_R", "hip_R", 0, -0.54f, 0}});
  auto map = MapHumanoid(s, nullptr, nullptr);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(),
            "not a humanoid: missing spine, chest, neck, head, leftUpperArm, leftLowerArm, "
            "leftHand, rightUpperArm, rightLowerArm, rightHand, leftFoot, rightFoot");
  auto partial = MapHumanoidPartial(s, nullptr, nullptr);
  ASSERT_TRUE(partial.ok()) << partial.message();
  EXPECT_EQ((*partial)[HumanBone::kHips], s.FindJoint("root"));
  EXPECT_EQ((*partial)[HumanBone::kLeftUpperLeg], s.FindJoint("hip_L"));
  EXPECT_EQ((*partial)[HumanBone::kLeftLowerLeg], s.FindJoint("leg_L"));
}

// The Khronos Fox's joint names, with its rest geometry (cm, Y up, spine along +Z): every arm
// name is there, but the "arms" are front legs hanging from a horizontal spine.
std::vector<J> FoxJoints(bool upright) {
  std::vector<J> j = {{"_rootJoint", "", 0, 0, 0},
                      {"b_Root_00", "_rootJoint", 0, 0, 0},
                      {"b_Hip_01", "b_Root_00", 0, 40.8f, -24.6f},
                      {"b_Spine01_02", "b_Hip_01", 0, 12.0f, 4.6f},
                      {"b_Spine02_03", "b_Spine01_02", 0, -1.2f, 21.6f},
                      {"b_Neck_04", "b_Spine02_03", 0, 0.9f, 25.6f},
                      {"b_Head_05", "b_Neck_04", 0, 8.1f, 10.6f},
                      {"b_RightUpperArm_06", "b_Spine02_03", -7.0f, -3.6f, 18.8f},
                      {"b_RightForeArm_07", "b_RightUpperArm_06", 0, -22.8f, -3.7f},
                      {"b_RightHand_08", "b_RightForeArm_07", 0, -18.6f, 5.5f},
                      {"b_LeftUpperArm_09", "b_Spine02_03", 7.0f, -3.6f, 18.8f},
                      {"b_LeftForeArm_010", "b_LeftUpperArm_09", 0, -22.8f, -3.7f},
                      {"b_LeftHand_011", "b_LeftForeArm_010", 0, -18.6f, 5.5f},
                      {"b_Tail01_012", "b_Hip_01", 0, 9.7f, -13.4f},
                      {"b_Tail02_013", "b_Tail01_012", 1.6f, -9.0f, -8.3f},
                      {"b_LeftLeg01_015", "b_Hip_01", 7.0f, 6.3f, -3.1f},
                      {"b_LeftLeg02_016", "b_LeftLeg01_015", 0, -18.6f, 3.6f},
                      {"b_LeftFoot01_017", "b_LeftLeg02_016", 0, -12.6f, -12.8f},
                      {"b_LeftFoot02_018", "b_LeftFoot01_017", 0, -15.0f, 5.1f},
                      {"b_RightLeg01_019", "b_Hip_01", -7.0f, 6.3f, -3.1f},
                      {"b_RightLeg02_020", "b_RightLeg01_019", 0, -18.6f, 3.6f},
                      {"b_RightFoot01_021", "b_RightLeg02_020", 0, -12.6f, -12.8f},
                      {"b_RightFoot02_022", "b_RightFoot01_021", 0, -15.0f, 5.1f}};
  if (upright) {
    // The same names on a standing body: spine up, arms from the top of the trunk.
    for (J& x : j) {
      if (x.name == "b_Spine01_02" || x.name == "b_Spine02_03" || x.name == "b_Neck_04") {
        x.y = 20.0f;
        x.z = 0.0f;
      }
      if (x.name == "b_Head_05") x.y = 10.0f, x.z = 0.0f;
      if (x.name.find("UpperArm") != std::string::npos) x.y = 12.0f, x.z = 0.0f;
    }
  }
  return j;
}

TEST(HumanoidMapping, QuadrupedFrontLegsAreNotArms) {
  Skeleton fox = Make(FoxJoints(false));
  auto map = MapHumanoid(fox, nullptr, nullptr);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(),
            "not a humanoid: missing leftUpperArm, leftLowerArm, leftHand, rightUpperArm, "
            "rightLowerArm, rightHand");
  // The rule is geometric, not a list of names: the same names standing upright map.
  Skeleton standing = Make(FoxJoints(true));
  auto upright = MapHumanoid(standing, nullptr, nullptr);
  ASSERT_TRUE(upright.ok()) << upright.message();
  EXPECT_EQ((*upright)[HumanBone::kLeftUpperArm], standing.FindJoint("b_LeftUpperArm_09"));
  EXPECT_EQ((*upright)[HumanBone::kHips], standing.FindJoint("b_Hip_01"));
  EXPECT_EQ((*upright)[HumanBone::kLeftUpperLeg], standing.FindJoint("b_LeftLeg01_015"));
  EXPECT_EQ((*upright)[HumanBone::kLeftLowerLeg], standing.FindJoint("b_LeftLeg02_016"));
  EXPECT_EQ((*upright)[HumanBone::kLeftFoot], standing.FindJoint("b_LeftFoot01_017"));
  // A user who insists may still map the front legs as arms.
  UserMapping user;
  user.entries = {{"leftUpperArm", "b_LeftUpperArm_09"},  {"leftLowerArm", "b_LeftForeArm_010"},
                  {"leftHand", "b_LeftHand_011"},         {"rightUpperArm", "b_RightUpperArm_06"},
                  {"rightLowerArm", "b_RightForeArm_07"}, {"rightHand", "b_RightHand_08"}};
  EXPECT_OK(MapHumanoid(fox, nullptr, &user));
}

TEST(HumanoidMapping, DegenerateZeroRestIsNotJudged) {
  // CC3-like zero-rotation rest: every offset along +Y, so the legs point up like the spine.
  std::vector<J> j = MixamoNames("");
  for (J& x : j) {
    float len = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z);
    x.x = 0, x.z = 0, x.y = len;
  }
  Skeleton s = Make(j);
  ExpectMapping(s, MapHumanoid(s, nullptr, nullptr), MixamoExpect(""));
}

TEST(HumanoidMapping, UserMappingOverridesNamesAndHint) {
  Skeleton s = Make(MixamoNames(""));
  HumanoidMap hint;
  hint[HumanBone::kChest] = s.FindJoint("Spine2");
  hint[HumanBone::kHead] = s.FindJoint("Head");
  auto withHint = MapHumanoid(s, &hint, nullptr);
  ASSERT_TRUE(withHint.ok()) << withHint.message();
  EXPECT_EQ((*withHint)[HumanBone::kChest], s.FindJoint("Spine2"));
  // Above the hinted chest, nothing is left for the upper chest.
  EXPECT_EQ((*withHint)[HumanBone::kUpperChest], -1);

  auto user = ParseUserMapping(R"({"chest": "Spine", "spine": "Hips", "hips": ""})");
  ASSERT_TRUE(user.ok()) << user.message();
  auto broken = MapHumanoid(s, &hint, &*user);
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.message(), "not a humanoid: missing hips");

  auto user2 = ParseUserMapping(R"({"CHEST": "Spine", "upperChest": "Spine2"})");
  ASSERT_TRUE(user2.ok()) << user2.message();
  // The user's chest is the first joint above the hips: no joint is left for the spine.
  auto noSpine = MapHumanoid(s, &hint, &*user2);
  ASSERT_FALSE(noSpine.ok());
  EXPECT_EQ(noSpine.message(), "not a humanoid: missing spine");
  auto map = MapHumanoidPartial(s, &hint, &*user2);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kChest], s.FindJoint("Spine"));
  EXPECT_EQ((*map)[HumanBone::kUpperChest], s.FindJoint("Spine2"));
  EXPECT_EQ((*map)[HumanBone::kHips], s.FindJoint("Hips"));
  EXPECT_EQ((*map)[HumanBone::kSpine], -1);
}

TEST(HumanoidMapping, EmptyUserEntryUnmapsABone) {
  Skeleton s = Make(MixamoNames(""));
  auto user = ParseUserMapping(R"({"leftToes": "", "upperChest": ""})");
  ASSERT_TRUE(user.ok()) << user.message();
  auto map = MapHumanoid(s, nullptr, &*user);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kLeftToes], -1);
  EXPECT_EQ((*map)[HumanBone::kUpperChest], -1);
  EXPECT_EQ((*map)[HumanBone::kRightToes], s.FindJoint("RightToeBase"));
  auto required = ParseUserMapping(R"({"leftHand": ""})");
  ASSERT_TRUE(required.ok());
  map = MapHumanoid(s, nullptr, &*required);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(), "not a humanoid: missing leftHand");
}

TEST(HumanoidMapping, SpecificLegWordBeatsAmbiguousHip) {
  std::vector<J> j = MixamoNames("");
  std::vector<J> out;
  for (J x : j) {
    // Insert a helper "LeftHip"/"RightHip" between Hips and the up legs.
    if (x.name == "LeftUpLeg" || x.name == "RightUpLeg") {
      std::string side = x.name == "LeftUpLeg" ? "Left" : "Right";
      out.push_back(J{side + "Hip", "Hips", x.x, 0, 0});
      x.parent = side + "Hip";
      x.x = 0;
    }
    out.push_back(x);
  }
  Skeleton s = Make(out);
  auto map = MapHumanoid(s, nullptr, nullptr);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kLeftUpperLeg], s.FindJoint("LeftUpLeg"));
  EXPECT_EQ((*map)[HumanBone::kRightUpperLeg], s.FindJoint("RightUpLeg"));
  EXPECT_EQ((*map)[HumanBone::kHips], s.FindJoint("Hips"));
}

TEST(HumanoidMapping, UserMappingRescuesUnknownNames) {
  Skeleton s = Make(MixamoNames(""));
  // Rename the left elbow to something no table knows.
  Skeleton odd = s;
  odd.names[odd.FindJoint("LeftForeArm")] = "Bone.017";
  auto failed = MapHumanoid(odd, nullptr, nullptr);
  ASSERT_FALSE(failed.ok());
  EXPECT_EQ(failed.message(), "not a humanoid: missing leftLowerArm, leftHand");
  auto user = ParseUserMapping(R"({"leftLowerArm": "Bone.017"})");
  ASSERT_TRUE(user.ok());
  auto map = MapHumanoid(odd, nullptr, &*user);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kLeftLowerArm], odd.FindJoint("Bone.017"));
  EXPECT_EQ((*map)[HumanBone::kLeftHand], odd.FindJoint("LeftHand"));
}

TEST(HumanoidMapping, UserMappingErrors) {
  Skeleton s = Make(MixamoNames(""));
  UserMapping user;
  user.entries = {{"leftUpperArm", "Bip01 L UpperArm"}};
  auto map = MapHumanoid(s, nullptr, &user);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(),
            "humanoid mapping: leftUpperArm: no joint named 'Bip01 L UpperArm' in the skeleton");
  // A pinned joint that breaks the tree is an error naming both joints.
  user.entries = {{"leftLowerArm", "RightForeArm"}};
  map = MapHumanoid(s, nullptr, &user);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(),
            "not a humanoid: leftLowerArm 'RightForeArm' is not below leftUpperArm 'LeftArm' in "
            "the joint tree");
  user.entries = {{"rightUpperArm", "LeftArm"}};
  map = MapHumanoid(s, nullptr, &user);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(), "not a humanoid: rightUpperArm 'LeftArm' is also leftUpperArm");
  HumanoidMap hint;
  hint[HumanBone::kHead] = 999;
  map = MapHumanoid(s, &hint, nullptr);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(), "humanoid hint: head has joint index 999 outside the skeleton");
}

TEST(HumanoidMapping, ParseUserMappingErrors) {
  auto bad = ParseUserMapping("{\"leftUpperArm\": ");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "humanoid mapping: not valid JSON");
  bad = ParseUserMapping("[\"leftUpperArm\"]");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(),
            "humanoid mapping: expected a JSON object {\"leftUpperArm\": \"joint\"}");
  bad = ParseUserMapping(R"({"leftElbow": "x"})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "humanoid mapping: unknown humanoid bone 'leftElbow'");
  bad = ParseUserMapping(R"({"leftHand": 3})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "humanoid mapping: the value of 'leftHand' must be a joint name string");
  bad = ParseUserMapping("");
  EXPECT_FALSE(bad.ok());
  bad = ParseUserMapping(R"({"Hips": "a", "hips": "b"})");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "humanoid mapping: 'Hips' and 'hips' both name hips");
  auto good = ParseUserMapping(R"({"leftUpperArm": "Bip01 L UpperArm", "Hips": "Bip01 Pelvis"})");
  ASSERT_TRUE(good.ok()) << good.message();
  ASSERT_EQ(good->entries.size(), 2u);
  // Canonical spelling is restored; nlohmann keeps object keys sorted.
  EXPECT_EQ(good->entries[0], (std::pair<std::string, std::string>("hips", "Bip01 Pelvis")));
  EXPECT_EQ(good->entries[1],
            (std::pair<std::string, std::string>("leftUpperArm", "Bip01 L UpperArm")));
}

TEST(HumanoidMapping, HintWinsOverNames) {
  Skeleton s = Make(VrmNames());
  // A (deliberately odd but valid) hint: the upper chest as the chest.
  HumanoidMap hint;
  for (int i = 0; i < kHumanBoneCount; ++i)
    hint.joint[i] = s.FindJoint(HumanBoneName(static_cast<HumanBone>(i)));
  hint[HumanBone::kChest] = s.FindJoint("upperChest");
  hint[HumanBone::kUpperChest] = -1;
  auto map = MapHumanoid(s, &hint, nullptr);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kChest], s.FindJoint("upperChest"));
  EXPECT_EQ((*map)[HumanBone::kUpperChest], -1);
  EXPECT_EQ((*map)[HumanBone::kLeftHand], s.FindJoint("leftHand"));
}

TEST(HumanoidMapping, CandidatesRestrictMatching) {
  // A mesh node called "Head" outside the skin must not be taken for the head.
  std::vector<J> j = MixamoNames("");
  j.insert(j.begin(), J{"Scene", "", 0, 0, 0});
  j[1].parent = "Scene";
  j.push_back(J{"LeftHand.mesh", "Scene", 0, 0, 0});
  Skeleton s = Make(j);
  std::vector<int> skin;
  for (int i = 0; i < s.jointCount(); ++i)
    if (s.names[i] != "Scene" && s.names[i] != "LeftHand.mesh" && s.names[i] != "LeftToeBase")
      skin.push_back(i);
  auto map = MapHumanoid(s, nullptr, nullptr, skin);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kLeftToes], -1);  // not a skin joint
  EXPECT_EQ((*map)[HumanBone::kRightToes], s.FindJoint("RightToeBase"));
  // Without the left hand in the skin, the left arm is incomplete.
  skin.erase(std::find(skin.begin(), skin.end(), s.FindJoint("LeftHand")));
  map = MapHumanoid(s, nullptr, nullptr, skin);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(), "not a humanoid: missing leftHand");
}

TEST(HumanoidMapping, EmptyAndMalformedSkeletons) {
  Skeleton empty;
  auto map = MapHumanoid(empty, nullptr, nullptr);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message().rfind("not a humanoid: missing hips, spine", 0), 0u);
  Skeleton bad = Make(VrmNames());
  bad.parents[0] = 5;  // a parent after its child
  map = MapHumanoid(bad, nullptr, nullptr);
  ASSERT_FALSE(map.ok());
  EXPECT_EQ(map.message(), "not a humanoid: joint 0 has a parent that does not come before it");
  // A long chain must not recurse.
  std::vector<J> chain;
  chain.push_back({"b0", "", 0, 0, 0});
  for (int i = 1; i < 3000; ++i)
    chain.push_back({"b" + std::to_string(i), "b" + std::to_string(i - 1), 0, 0.01f, 0});
  EXPECT_FALSE(MapHumanoid(Make(chain), nullptr, nullptr).ok());
}

TEST(HumanoidMapping, ThousandsOfLookalikeNamesStayBounded) {
  // Hostile input: a deep chain of "LeftArm" joints and a wide fan of "LeftForeArm" leaves. The
  // search caps its tries, so this returns (and maps the left arm to the topmost pair).
  std::vector<J> j = MixamoNames("");
  std::string parent = "LeftShoulder";
  for (int i = 0; i < 2000; ++i) {
    j.push_back(J{"LeftArm", parent, 0.001f, 0, 0});
    parent = "LeftArm#" + std::to_string(i);
    j.back().name = parent;
  }
  for (int i = 0; i < 2000; ++i) j.push_back(J{"LeftForeArm", "Spine", 0, 0, 0});
  Skeleton s = Make(j);
  for (int i = 0; i < s.jointCount(); ++i)
    if (s.names[i].rfind("LeftArm#", 0) == 0) s.names[i] = "LeftArm";
  auto map = MapHumanoid(s, nullptr, nullptr);
  ASSERT_TRUE(map.ok()) << map.message();
  EXPECT_EQ((*map)[HumanBone::kLeftUpperArm], s.FindJoint("LeftArm"));
  EXPECT_EQ(s.names[(*map)[HumanBone::kLeftLowerArm]], "LeftForeArm");
  EXPECT_EQ(s.parents[(*map)[HumanBone::kLeftLowerArm]], s.FindJoint("LeftArm"));
}

// ---------------------------------------------------------------------------------------------
// The shared data files (SOURCES.md), through the real loaders. Skinned files match only their
// skin joints, as BuildCharacter does.

Expected<HumanoidMap> MapFile(const std::string& relative, Skeleton* skeletonOut) {
  std::vector<uint8_t> bytes = test::ReadBytes(test::SharedData(relative));
  LoadOptions options;
  options.name = relative;
  auto asset = LoadAsset(bytes, options);
  if (!asset.ok()) return Status::Error("load: " + asset.message());
  *skeletonOut = asset->skeleton;
  std::vector<int> candidates;
  if (!asset->skins.empty()) candidates = asset->SkinJoints();
  return MapHumanoid(asset->skeleton, asset->hasHumanoidHint ? &asset->humanoidHint : nullptr,
                     nullptr, candidates);
}

std::string Joint(const Skeleton& s, const HumanoidMap& m, HumanBone b) {
  return m[b] < 0 ? "(none)" : s.names[m[b]];
}

TEST(HumanoidSharedData, EveryHumanoidFileMaps) {
  EGOMAP_REQUIRE_SHARED_DATA();
  for (const char* file :
       {"characters/khronos_CesiumMan.glb", "characters/khronos_RiggedFigure.glb",
        "characters/quaternius_Wizard.glb", "characters/quaternius_Robot.glb",
        "characters/stamenov_girl.glb", "characters/valid_White_F_2_Busi.glb",
        "characters/valid_White_M_2_Medi.glb", "characters/vrmc_isBinary_Overrides.vrm",
        "characters/rltonoli_target_skeleton.bvh", "motions/three-vrm_test.vrma",
        "motions/cmu_01_01_cgspeed_assimp.bvh", "motions/cmu_02_10_wash_self_iclone-ccrig.bvh",
        "motions/cmu_05_03_folding_arms_iclone-ccrig.bvh",
        "motions/cmu_05_04_folding_arms_iclone-ccrig.bvh",
        "motions/rltonoli_source_animation-boca.bvh",
        "motions/rltonoli_source_animation-entender.bvh"}) {
    SCOPED_TRACE(file);
    Skeleton s;
    auto map = MapFile(file, &s);
    ASSERT_TRUE(map.ok()) << map.message();
    EXPECT_TRUE(map->MissingRequired().empty());
    // Left and right never come from the same joint or the opposite side's name.
    for (auto [l, r] : {std::pair{HumanBone::kLeftHand, HumanBone::kRightHand},
                        std::pair{HumanBone::kLeftFoot, HumanBone::kRightFoot}}) {
      EXPECT_NE((*map)[l], (*map)[r]);
      std::string ln = Joint(s, *map, l), rn = Joint(s, *map, r);
      EXPECT_EQ(ln.find("Right"), std::string::npos) << ln;
      EXPECT_EQ(rn.find("Left"), std::string::npos) << rn;
    }
  }
}

TEST(HumanoidSharedData, StructureDecidesOnRealRigs) {
  EGOMAP_REQUIRE_SHARED_DATA();
  struct Case {
    const char* file;
    HumanBone bone;
    const char* joint;
  };
  // Each line is a rule of docs/humanoid-mapping.md seen on a real file.
  const Case cases[] = {
      // Khronos numbered chains: the tree order, not the numbers.
      {"characters/khronos_CesiumMan.glb", HumanBone::kLeftUpperArm, "Skeleton_arm_joint_L__4_"},
      {"characters/khronos_CesiumMan.glb", HumanBone::kLeftHand, "Skeleton_arm_joint_L__2_"},
      {"characters/khronos_CesiumMan.glb", HumanBone::kRightHand, "Skeleton_arm_joint_R__3_"},
      {"characters/khronos_CesiumMan.glb", HumanBone::kHead, "Skeleton_neck_joint_2"},
      {"characters/khronos_RiggedFigure.glb", HumanBone::kLeftToes, "leg_joint_L_5"},
      // Quaternius: "Body" carries legs and spine; the IK feet hang from the root.
      {"characters/quaternius_Wizard.glb", HumanBone::kHips, "Body"},
      {"characters/quaternius_Wizard.glb", HumanBone::kSpine, "Hips"},
      {"characters/quaternius_Wizard.glb", HumanBone::kLeftFoot, "Foot.L"},
      {"characters/quaternius_Wizard.glb", HumanBone::kLeftHand, "Fist.L"},
      {"characters/quaternius_Robot.glb", HumanBone::kRightFoot, "Foot.R"},
      {"characters/quaternius_Robot.glb", HumanBone::kLeftHand, "Palm2.L"},  // middle finger
      {"characters/stamenov_girl.glb", HumanBone::kHips, "Root"},
      {"characters/stamenov_girl.glb", HumanBone::kChest, "UpperSpine"},
      // Mixamo names without the prefix.
      {"characters/valid_White_F_2_Busi.glb", HumanBone::kUpperChest, "Spine2"},
      {"characters/valid_White_F_2_Busi.glb", HumanBone::kLeftToes, "LeftToeBase"},
      // MakeHuman: root carries the legs; first of each twist pair.
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kHips, "root"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kSpine, "spine05"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kLeftShoulder, "shoulder01.L"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kLeftUpperArm, "upperarm01.L"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kLeftLowerArm, "lowerarm01.L"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kLeftHand, "wrist.L"},
      {"characters/rltonoli_target_skeleton.bvh", HumanBone::kRightLowerLeg, "lowerleg01.R"},
      // CMU: LHipJoint and Neck1 are extras.
      {"motions/cmu_01_01_cgspeed_assimp.bvh", HumanBone::kLeftUpperLeg, "LeftUpLeg"},
      {"motions/cmu_01_01_cgspeed_assimp.bvh", HumanBone::kNeck, "Neck"},
      // CC3: hips above the pelvis, no twist or share bones.
      {"motions/cmu_02_10_wash_self_iclone-ccrig.bvh", HumanBone::kHips, "CC_Base_Hip"},
      {"motions/cmu_02_10_wash_self_iclone-ccrig.bvh", HumanBone::kLeftLowerArm,
       "CC_Base_L_Forearm"},
      {"motions/cmu_02_10_wash_self_iclone-ccrig.bvh", HumanBone::kRightToes, "CC_Base_R_ToeBase"},
      {"motions/cmu_02_10_wash_self_iclone-ccrig.bvh", HumanBone::kNeck, "CC_Base_NeckTwist01"},
      // Vicon: four spine joints, ForeFoot skipped.
      {"motions/rltonoli_source_animation-boca.bvh", HumanBone::kUpperChest, "Spine3"},
      {"motions/rltonoli_source_animation-boca.bvh", HumanBone::kLeftToes, "LeftToeBase"},
      // The VRM and VRMA humanoid extensions.
      {"characters/vrmc_isBinary_Overrides.vrm", HumanBone::kLeftToes, "Toes.L"},
      {"motions/three-vrm_test.vrma", HumanBone::kRightUpperArm, "rightUpperArm"},
  };
  std::map<std::string, std::pair<Skeleton, Expected<HumanoidMap>>> loaded;
  for (const Case& c : cases) {
    SCOPED_TRACE(std::string(c.file) + " " + HumanBoneName(c.bone));
    auto it = loaded.find(c.file);
    if (it == loaded.end()) {
      Skeleton s;
      auto map = MapFile(c.file, &s);
      it = loaded.emplace(c.file, std::make_pair(s, map)).first;
    }
    const Expected<HumanoidMap>& map = it->second.second;
    ASSERT_TRUE(map.ok()) << map.message();
    EXPECT_EQ(Joint(it->second.first, *map, c.bone), c.joint);
  }
}

TEST(HumanoidSharedData, FoxAndGreenmanAreRejected) {
  EGOMAP_REQUIRE_SHARED_DATA();
  Skeleton s;
  auto fox = MapFile("characters/khronos_Fox_nonhumanoid.glb", &s);
  ASSERT_FALSE(fox.ok());
  EXPECT_EQ(fox.message(),
            "not a humanoid: missing leftUpperArm, leftLowerArm, leftHand, rightUpperArm, "
            "rightLowerArm, rightHand");
  auto greenman = MapFile("characters/ipzaur_greenman.glb", &s);
  ASSERT_FALSE(greenman.ok());
  EXPECT_EQ(greenman.message(),
            "not a humanoid: missing spine, chest, neck, head, leftUpperArm, leftLowerArm, "
            "leftHand, rightUpperArm, rightLowerArm, rightHand, leftFoot, rightFoot");
}

}  // namespace
}  // namespace egomap
