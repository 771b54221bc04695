// `egomap eval` end to end: runs the built binary (cli/eval.cc) with the three methods (egocentric,
// baseline, three.js retargetClip in Node) on a shipped contact motion and reads its JSON back.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"

namespace egomap {
namespace {

std::string Binary() { return test::CliBinary(); }

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

using EvalRun = test::CliRun;
std::string Quote(const std::string& s) { return test::ShellQuote(s); }
EvalRun RunEval(const std::string& args) { return test::RunCli("eval " + args); }

class CliEval : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(Exists(Binary())) << Binary() << " is missing: build the egomap_cli target first";
    motion_ = test::SourcePath("assets/motions/hands_on_belly.glb");
    target_ = test::SourcePath("assets/characters/child.glb");
    if (!Exists(motion_) || !Exists(target_)) GTEST_SKIP() << "shipped assets not generated";
  }
  std::string motion_, target_;
};

TEST_F(CliEval, ThreeMethodsOnAContactMotion) {
  if (!Exists(test::SourcePath("node_modules/three/package.json")))
    GTEST_SKIP() << "npm three is not installed (scripts/bootstrap runs npm ci)";
  const std::string dir = test::UniqueTempPath("egomap_eval_test");
  ASSERT_EQ(std::system(("mkdir -p " + Quote(dir)).c_str()), 0);
  const std::string json = dir + "/eval.json";
  const EvalRun r =
      RunEval("--motion " + Quote(motion_) + " --target " + Quote(target_) + " --json " +
              Quote(json) + " --csv-dir " + Quote(dir) + " --svg-dir " + Quote(dir));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("egocentric"), std::string::npos) << r.out;  // the printed table
  EXPECT_NE(r.out.find("threejs"), std::string::npos) << r.out;

  const nlohmann::json doc = nlohmann::json::parse(test::ReadText(json), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  ASSERT_TRUE(doc.contains("runs") && doc["runs"].is_array() && doc["runs"].size() == 1);
  const nlohmann::json& run = doc["runs"][0];
  ASSERT_TRUE(run.contains("methods") && run["methods"].is_object());
  ASSERT_TRUE(run.contains("frames") && run["frames"].is_number_integer());
  const int frames = run["frames"].get<int>();
  EXPECT_GT(frames, 10);
  for (const char* method : {"egocentric", "baseline", "threejs"}) {
    ASSERT_TRUE(run["methods"].contains(method)) << method;
    const nlohmann::json& m = run["methods"][method];
    for (const char* key :
         {"meanContactError", "maxContactError", "maxTrunkPenetration", "maxCapsulePenetration",
          "meanOrderViolations", "fidelityMeanDegrees", "fidelityMaxDegrees", "maxJump",
          "meanFootHeight", "meanFootSlide", "cpuMsPerFrame", "contactSamples"}) {
      ASSERT_TRUE(m.contains(key) && m[key].is_number()) << method << "." << key;
      EXPECT_GE(m[key].get<double>(), 0.0) << method << "." << key;
    }
    EXPECT_EQ(m["frames"].get<int>(), frames) << method;
  }
  const nlohmann::json& ego = run["methods"]["egocentric"];
  const nlohmann::json& base = run["methods"]["baseline"];
  // Hands on the belly is a contact motion: the source has contacts, and the egocentric mode keeps
  // them better than the baseline on the smaller child.
  EXPECT_GT(ego["contactSamples"].get<int>(), frames / 2);
  EXPECT_LT(ego["meanContactError"].get<double>(), base["meanContactError"].get<double>());
  // The baseline is its own fidelity reference.
  EXPECT_NEAR(base["fidelityMaxDegrees"].get<double>(), 0.0, 0.5);

  // Per-frame CSV (header + one row per frame) and the SVG plot.
  const std::string csv = test::ReadText(dir + "/hands_on_belly__child.csv");
  size_t lines = 0;
  for (char c : csv) lines += c == '\n';
  EXPECT_EQ(lines, static_cast<size_t>(frames) + 1);
  EXPECT_NE(csv.find("threejs_contact_error_mean"), std::string::npos);
  const std::string svg = test::ReadText(dir + "/hands_on_belly__child.svg");
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("<polyline"), std::string::npos);
}

// With --source the motion file's clip moves onto the source by joint name, in egomap and in the
// three.js script alike. Our generated rigs share rest orientations, so three.js's world-rotation
// copy must then equal the baseline frame for frame, also when subsampled (same frame times).
TEST_F(CliEval, ThreejsMatchesBaselineOnRigsWithTheSameRest) {
  if (!Exists(test::SourcePath("node_modules/three/package.json")))
    GTEST_SKIP() << "npm three is not installed (scripts/bootstrap runs npm ci)";
  const std::string performer = test::SourcePath("assets/characters/performer.glb");
  const std::string clapping = test::SourcePath("assets/motions/clapping.glb");
  const std::string woman = test::SourcePath("assets/characters/woman.glb");
  if (!Exists(performer) || !Exists(clapping) || !Exists(woman)) GTEST_SKIP() << "assets missing";
  const std::string json = test::UniqueTempPath("egomap_eval_source.json");
  const EvalRun r = RunEval("--source " + Quote(performer) + " --motion " + Quote(clapping) +
                            " --target " + Quote(woman) + " --max-frames 30 --json " + Quote(json));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(test::ReadText(json), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  const nlohmann::json& run = doc["runs"][0];
  EXPECT_GT(run["stride"].get<int>(), 1);
  const nlohmann::json& base = run["methods"]["baseline"];
  const nlohmann::json& three = run["methods"]["threejs"];
  ASSERT_GT(base["contactSamples"].get<int>(), 0);
  EXPECT_EQ(three["contactSamples"].get<int>(), base["contactSamples"].get<int>());
  EXPECT_NEAR(three["meanContactError"].get<double>(), base["meanContactError"].get<double>(),
              5e-4);
  EXPECT_NEAR(three["maxJump"].get<double>(), base["maxJump"].get<double>(), 2e-3);
}

TEST_F(CliEval, RejectsBadArguments) {
  EvalRun r = RunEval("--target " + Quote(target_));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("missing --motion"), std::string::npos) << r.err;
  r = RunEval("--motion " + Quote(motion_) + " --target " + Quote(target_) + " --max-frames x");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("--max-frames"), std::string::npos) << r.err;
  r = RunEval("--motion /nonexistent.glb --target " + Quote(target_) + " --no-threejs");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/nonexistent.glb"), std::string::npos) << r.err;
}

TEST_F(CliEval, SubsamplesLongClipsWithoutThreejs) {
  const std::string json = test::UniqueTempPath("egomap_eval_sub.json");
  const EvalRun r = RunEval("--motion " + Quote(motion_) + " --target " + Quote(target_) +
                            " --no-threejs --max-frames 20 --json " + Quote(json));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(test::ReadText(json), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  const nlohmann::json& run = doc["runs"][0];
  EXPECT_LE(run["frames"].get<int>(), 20);
  EXPECT_GT(run["stride"].get<int>(), 1);
  EXPECT_FALSE(run["methods"].contains("threejs"));
  EXPECT_TRUE(run["methods"].contains("egocentric"));
}

// The skin metric in the JSON (docs/evaluation.md "Contact on the skin"): both sides skinned, some
// contacts measured; onto the performer itself the baseline gives every contact back unchanged.
TEST_F(CliEval, SkinContactsInTheJson) {
  const std::string performer = test::SourcePath("assets/characters/performer.glb");
  const std::string json = test::UniqueTempPath("egomap_eval_skin.json");
  const EvalRun r = RunEval("--motion " + Quote(motion_) + " --target " + Quote(target_) +
                            " --target " + Quote(performer) + " --no-threejs --json " + Quote(json));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("skin contacts (skin source, skin target)"), std::string::npos) << r.out;
  const nlohmann::json doc = nlohmann::json::parse(test::ReadText(json), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  ASSERT_EQ(doc["runs"].size(), 2u);
  for (const nlohmann::json& run : doc["runs"]) {
    for (const char* method : {"egocentric", "baseline"}) {
      const nlohmann::json& skin = run["methods"][method]["skin"];
      EXPECT_EQ(skin["sourceSurface"], "skin");
      EXPECT_EQ(skin["targetSurface"], "skin");
      EXPECT_GT(skin["measured"].get<int>(), 0);
      EXPECT_LE(skin["kept"].get<int>(), skin["measured"].get<int>());
    }
  }
  const nlohmann::json& self = doc["runs"][1]["methods"]["baseline"]["skin"];
  EXPECT_EQ(self["kept"].get<int>(), self["measured"].get<int>());
  EXPECT_LT(self["meanAbsGapChange"].get<double>(), 1e-4);
}

}  // namespace
}  // namespace egomap
