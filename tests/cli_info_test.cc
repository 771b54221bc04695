// `egomap info` end to end: runs the built binary and parses its JSON (cli/info.cc).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "test_util.h"

namespace egomap {
namespace {

using RunResult = test::CliRun;

std::string Binary() { return test::CliBinary(); }

std::string Quote(const std::string& s) { return test::ShellQuote(s); }
RunResult RunEgomap(const std::string& args) { return test::RunCli(args); }

class CliInfo : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(Binary().c_str(), &st), 0)
        << Binary() << " is missing: build the egomap_cli target (cmake --build ... ) first";
  }
  // Runs info on a file and parses stdout; fails the test when it is not a JSON object.
  nlohmann::json Info(const std::string& args) {
    RunResult r = RunEgomap("info " + args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");
    nlohmann::json j = nlohmann::json::parse(r.out, nullptr, false);
    EXPECT_TRUE(j.is_object()) << r.out;
    return j.is_object() ? j : nlohmann::json::object();
  }
};

TEST_F(CliInfo, SkinnedGltfHumanoid) {
  EGOMAP_REQUIRE_SHARED_DATA();
  nlohmann::json j = Info(Quote(test::SharedData("characters/khronos_CesiumMan.glb")));
  EXPECT_EQ(j.value("format", ""), "gltf");
  EXPECT_EQ(j.value("joints", 0), 19);
  ASSERT_TRUE(j["jointNames"].is_array());
  EXPECT_EQ(j["jointNames"].size(), 19u);
  EXPECT_TRUE(j.value("skinned", false));
  EXPECT_EQ(j.value("units", ""), "m");
  const nlohmann::json& h = j["humanoid"];
  EXPECT_TRUE(h.value("ok", false));
  EXPECT_TRUE(h["missing"].is_array() && h["missing"].empty());
  EXPECT_EQ(h["mapped"].value("leftUpperArm", ""), "Skeleton_arm_joint_L__4_");
  EXPECT_EQ(h["mapped"].value("head", ""), "Skeleton_neck_joint_2");
  EXPECT_EQ(h["mapped"].size(), 19u);  // 17 required + both toes, no shoulders or upper chest
  // SOURCES.md: about 1.2 m to the neck joint, so a standing height between 1.2 and 1.8 m.
  EXPECT_GT(j.value("height", 0.0), 1.2);
  EXPECT_LT(j.value("height", 0.0), 1.8);
  EXPECT_EQ(j.value("heightSource", ""), "character");
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_NEAR(j["clips"][0].value("duration", 0.0), 2.0, 0.05);
  EXPECT_GT(j["clips"][0].value("frames", 0), 1);
  EXPECT_TRUE(j["warnings"].is_array());
}

TEST_F(CliInfo, BvhClipAndUnits) {
  EGOMAP_REQUIRE_SHARED_DATA();
  nlohmann::json j = Info(Quote(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh")));
  EXPECT_EQ(j.value("format", ""), "bvh");
  EXPECT_FALSE(j.value("skinned", true));
  EXPECT_EQ(j.value("units", ""), "cmu");
  EXPECT_TRUE(j["humanoid"].value("ok", false));
  EXPECT_EQ(j["humanoid"]["mapped"].value("spine", ""), "LowerBack");
  EXPECT_EQ(j["humanoid"]["mapped"].value("leftUpperLeg", ""), "LeftUpLeg");
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_EQ(j["clips"][0].value("frames", 0), 2752);  // SOURCES.md: 2752 frames @120 fps
  EXPECT_NEAR(j["clips"][0].value("fps", 0.0), 120.0, 0.01);
  // About 1.5 m to the head joint (SOURCES.md): the standing height is above that.
  EXPECT_GT(j.value("height", 0.0), 1.4);
  EXPECT_LT(j.value("height", 0.0), 1.9);
}

TEST_F(CliInfo, VrmUsesTheFileHumanoid) {
  EGOMAP_REQUIRE_SHARED_DATA();
  nlohmann::json j = Info(Quote(test::SharedData("characters/vrmc_isBinary_Overrides.vrm")));
  EXPECT_EQ(j.value("format", ""), "vrm");
  EXPECT_EQ(j["humanoid"].value("source", ""), "file");
  EXPECT_EQ(j["humanoid"]["mapped"].size(), 22u);
  EXPECT_EQ(j["humanoid"]["mapped"].value("upperChest", ""), "UpperChest");
}

TEST_F(CliInfo, NonHumanoidIsReportedNotFailed) {
  EGOMAP_REQUIRE_SHARED_DATA();
  nlohmann::json j = Info(Quote(test::SharedData("characters/khronos_Fox_nonhumanoid.glb")));
  EXPECT_FALSE(j["humanoid"].value("ok", true));
  EXPECT_EQ(j["humanoid"]["missing"],
            nlohmann::json({"leftUpperArm", "leftLowerArm", "leftHand", "rightUpperArm",
                            "rightLowerArm", "rightHand"}));
  EXPECT_EQ(j["humanoid"].value("error", ""),
            "not a humanoid: missing leftUpperArm, leftLowerArm, leftHand, rightUpperArm, "
            "rightLowerArm, rightHand");
  EXPECT_EQ(j["humanoid"]["mapped"].value("hips", ""), "b_Hip_01");
  EXPECT_EQ(j.value("joints", 0), 24);
  EXPECT_EQ(j["clips"].size(), 3u);
  EXPECT_GT(j.value("height", 0.0), 0.0);  // estimated from the skin
  EXPECT_EQ(j.value("heightSource", ""), "skin");
}

TEST_F(CliInfo, UserMappingFile) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const std::string mapping = test::UniqueTempPath("egomap_info_mapping.json");
  {
    std::ofstream f(mapping);
    f << R"({"leftUpperArm": "b_LeftUpperArm_09", "leftLowerArm": "b_LeftForeArm_010",
             "leftHand": "b_LeftHand_011", "rightUpperArm": "b_RightUpperArm_06",
             "rightLowerArm": "b_RightForeArm_07", "rightHand": "b_RightHand_08"})";
  }
  nlohmann::json j = Info(Quote(test::SharedData("characters/khronos_Fox_nonhumanoid.glb")) +
                          " --mapping " + Quote(mapping));
  EXPECT_EQ(j["humanoid"].value("source", ""), "user");
  EXPECT_TRUE(j["humanoid"]["missing"].empty());
  EXPECT_EQ(j["humanoid"]["mapped"].value("leftHand", ""), "b_LeftHand_011");
  {
    std::ofstream f(mapping);
    f << R"({"leftUpperArm": "NoSuchJoint"})";
  }
  const std::string fox = test::SharedData("characters/khronos_Fox_nonhumanoid.glb");
  RunResult r = RunEgomap("info " + Quote(fox) + " --mapping " + Quote(mapping));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "egomap: " + fox +
                       ": humanoid mapping: leftUpperArm: no joint named 'NoSuchJoint' in the "
                       "skeleton\n");
  {
    std::ofstream f(mapping);
    f << "{not json";
  }
  r = RunEgomap("info " + Quote(fox) + " --mapping " + Quote(mapping));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "egomap: " + mapping + ": humanoid mapping: not valid JSON\n");
  std::remove(mapping.c_str());
}

// A .gltf with its buffer in a sibling .bin: RiggedFigure's GLB chunks written out as two files.
TEST_F(CliInfo, GltfWithExternalBuffer) {
  EGOMAP_REQUIRE_SHARED_DATA();
  std::vector<uint8_t> glb =
      test::ReadBytes(test::SharedData("characters/khronos_RiggedFigure.glb"));
  auto u32 = [&](size_t at) {
    return static_cast<uint32_t>(glb[at]) | static_cast<uint32_t>(glb[at + 1]) << 8 |
           static_cast<uint32_t>(glb[at + 2]) << 16 | static_cast<uint32_t>(glb[at + 3]) << 24;
  };
  ASSERT_GT(glb.size(), 28u);
  const uint32_t jsonLength = u32(12);
  ASSERT_LT(20u + jsonLength + 8u, glb.size());
  const size_t binAt = 20 + jsonLength;
  const uint32_t binLength = u32(binAt);
  ASSERT_LE(binAt + 8 + binLength, glb.size());
  nlohmann::json doc =
      nlohmann::json::parse(glb.begin() + 20, glb.begin() + 20 + jsonLength, nullptr, false);
  ASSERT_TRUE(doc.is_object() && doc["buffers"].is_array() && doc["buffers"].size() == 1u);
  doc["buffers"][0]["uri"] = "rigged figure.bin";
  const std::string dir = test::UniqueTempPath("");
  const std::string gltf = dir + "egomap_info_rigged.gltf", bin = dir + "rigged figure.bin";
  {
    std::ofstream f(gltf, std::ios::binary);
    f << doc.dump();
    std::ofstream b(bin, std::ios::binary);
    b.write(reinterpret_cast<const char*>(glb.data() + binAt + 8), binLength);
  }
  nlohmann::json j = Info(Quote(gltf));
  EXPECT_EQ(j.value("format", ""), "gltf");
  EXPECT_EQ(j.value("joints", 0), 19);
  EXPECT_TRUE(j["humanoid"].value("ok", false));
  EXPECT_EQ(j["humanoid"]["mapped"].value("leftHand", ""), "arm_joint_L_3");
  // Without the .bin the error names the buffer and the file that could not be read.
  std::remove(bin.c_str());
  RunResult r = RunEgomap("info " + Quote(gltf));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "egomap: " + gltf + ": buffer 'rigged figure.bin': " + bin +
                       ": cannot open the file\n");
  std::remove(gltf.c_str());
}

TEST_F(CliInfo, BadInputOneLineOnStderr) {
  const std::string bad = test::UniqueTempPath("egomap_info_bad.glb");
  {
    std::ofstream f(bad, std::ios::binary);
    f << "this is not a model";
  }
  RunResult r = RunEgomap("info " + Quote(bad));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.rfind("egomap: " + bad + ": ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
  std::remove(bad.c_str());

  const std::string missing = test::UniqueTempPath("egomap_info_does_not_exist.bvh");
  r = RunEgomap("info " + Quote(missing));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("egomap: " + missing + ": ", 0), 0u) << r.err;

  r = RunEgomap("info");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  r = RunEgomap("info --no-such-option x");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
}

TEST_F(CliInfo, TruncatedBvh) {
  EGOMAP_REQUIRE_SHARED_DATA();
  std::string text = test::ReadText(test::SharedData("motions/cmu_01_01_cgspeed_assimp.bvh"));
  const std::string cut = test::UniqueTempPath("egomap_info_cut.bvh");
  {
    std::ofstream f(cut, std::ios::binary);
    f << text.substr(0, text.size() / 2);  // the motion block ends mid-frame
  }
  RunResult r = RunEgomap("info " + Quote(cut));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err.rfind("egomap: " + cut + ": ", 0), 0u) << r.err;
  std::remove(cut.c_str());
}

}  // namespace
}  // namespace egomap
