// `egomap sweep` end to end (cli/sweep.cc): argument errors, and a small run (one motion, no
// generated body, two shipped characters as --character) whose JSON is read back.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "test_util.h"

namespace egomap {
namespace {

TEST(CliSweep, RejectsBadArguments) {
  test::CliRun r = test::RunCli("sweep --json /tmp/x.json");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("missing --motion"), std::string::npos) << r.err;
  r = test::RunCli("sweep --motion a.glb --json /tmp/x.json --stride 0");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("--stride"), std::string::npos) << r.err;
}

TEST(CliSweep, ScoresCharactersAndReportsTheOnesThatDoNotLoad) {
  const std::string json = test::UniqueTempPath("egomap_sweep.json");
  const std::string motion = test::SourcePath("assets/motions/hands_on_head.glb");
  const std::string child = test::SourcePath("assets/characters/child.glb");
  const std::string performer = test::SourcePath("assets/characters/performer.glb");
  const test::CliRun r = test::RunCli("sweep --motion " + test::ShellQuote(motion) +
                                      " --per-class 0 --stride 2 --character " +
                                      test::ShellQuote(child) + " --character " +
                                      test::ShellQuote(performer) +
                                      " --character /nonexistent.glb --json " +
                                      test::ShellQuote(json));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json doc = nlohmann::json::parse(test::ReadText(json), nullptr, false);
  ASSERT_FALSE(doc.is_discarded());
  EXPECT_EQ(doc["bodies"].size(), 0u);
  ASSERT_EQ(doc["characters"].size(), 3u);
  const nlohmann::json& c = doc["characters"][0];
  EXPECT_TRUE(c["skin"].get<bool>());
  const nlohmann::json& run = c["runs"][0];
  EXPECT_EQ(run["motion"], "hands_on_head");
  EXPECT_GT(run["egocentric"]["measured"].get<int>(), 0);
  EXPECT_EQ(c["summary"]["measured"], run["egocentric"]["measured"]);
  // The performer is the motion's own body: every contact comes back in the baseline.
  const nlohmann::json& self = doc["characters"][1]["summary"];
  EXPECT_EQ(self["baselineKept"], self["measured"]);
  EXPECT_FALSE(doc["characters"][2]["loaded"].get<bool>());
  EXPECT_NE(doc["characters"][2]["error"].get<std::string>().find("/nonexistent.glb"),
            std::string::npos);
}

}  // namespace
}  // namespace egomap
