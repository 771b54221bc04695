// The option list of retarget_options.h: names and ranges as documented, generic access that
// reads and writes the real fields, the range check Retargeter::Create runs, and the CLI flags
// made from it (retarget and eval take every flag the list names).
#include "egomap/retarget_options.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

TEST(RetargetOptions, TheListNamesEveryFieldInStructOrder) {
  std::vector<std::string> names;
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) names.push_back(info.name);
  const std::vector<std::string> expected = {
      "mode",           "debug",          "usePlanes", "epsilon",         "passes", "surfaceGap",
      "trunkClearance", "contactAnchor",  "passStep",  "importanceCutoff", "armPair",
      "handPair",       "effectorExtent", "footPlanting", "legsFollowSource", "reachLean", "paper"};
  EXPECT_EQ(names, expected);
  // The defaults the docs state (docs/choices.md): the list and the struct agree by construction,
  // these are the values themselves.
  const RetargetOptions defaults;
  EXPECT_EQ(defaults.mode, RetargetMode::kEgocentric);
  EXPECT_FALSE(defaults.debug);
  EXPECT_TRUE(defaults.usePlanes);
  EXPECT_EQ(defaults.epsilon, 1e-3f);
  EXPECT_EQ(defaults.passes, 2);
  EXPECT_EQ(defaults.passStep, 0.5f);
  EXPECT_EQ(defaults.importanceCutoff, 1e-4f);
  EXPECT_TRUE(defaults.surfaceGap && defaults.trunkClearance && defaults.contactAnchor &&
              defaults.armPair);
  EXPECT_FALSE(defaults.effectorExtent);
  EXPECT_FALSE(defaults.handPair);
  EXPECT_FALSE(defaults.paper);
  EXPECT_TRUE(defaults.footPlanting && defaults.legsFollowSource);
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    EXPECT_EQ(GetRetargetOption(defaults, info), info.defaultValue) << info.name;
    EXPECT_TRUE(RetargetOptionInRange(info, info.defaultValue)) << info.name;
    EXPECT_NE(std::string(info.help), "") << info.name;
    // A boolean's CLI flag says the opposite of its default: "no-..." turns a true default off,
    // a plain flag turns a false one on. A flipped default must rename its flag with it.
    if (info.type == OptionType::kBool && info.flag[0] != '\0') {
      EXPECT_EQ(std::string(info.flag).rfind("no-", 0) == 0, info.defaultValue != 0.0)
          << info.name << " --" << info.flag;
    }
  }
}

TEST(RetargetOptions, SetAndGetReachTheFields) {
  RetargetOptions o;
  SetRetargetOption(&o, *FindRetargetOption("passStep"), 0.25);
  SetRetargetOption(&o, *FindRetargetOption("passes"), 3);
  SetRetargetOption(&o, *FindRetargetOption("armPair"), 0);
  SetRetargetOption(&o, *FindRetargetOption("debug"), 1);
  SetRetargetOption(&o, *FindRetargetOption("mode"), 1);
  SetRetargetOption(&o, *FindRetargetOption("epsilon"), 0.002);
  EXPECT_EQ(o.passStep, 0.25f);
  EXPECT_EQ(o.passes, 3);
  EXPECT_FALSE(o.armPair);
  EXPECT_TRUE(o.debug);
  EXPECT_EQ(o.mode, RetargetMode::kBaseline);
  EXPECT_EQ(o.epsilon, 0.002f);
  EXPECT_EQ(GetRetargetOption(o, *FindRetargetOption("passes")), 3.0);
  EXPECT_EQ(FindRetargetOption("nope"), nullptr);
  RetargetMode mode = RetargetMode::kEgocentric;
  EXPECT_TRUE(ParseRetargetMode("baseline", &mode));
  EXPECT_EQ(mode, RetargetMode::kBaseline);
  EXPECT_FALSE(ParseRetargetMode("sideways", &mode));
  EXPECT_EQ(mode, RetargetMode::kBaseline);
}

TEST(RetargetOptions, RangesInWordsAndTheCheck) {
  EXPECT_EQ(RetargetOptionRange(*FindRetargetOption("passStep")), "in (0, 1]");
  EXPECT_EQ(RetargetOptionRange(*FindRetargetOption("importanceCutoff")), "in [0, 0.5)");
  EXPECT_EQ(RetargetOptionRange(*FindRetargetOption("passes")), "1 to 4");
  EXPECT_EQ(RetargetOptionRange(*FindRetargetOption("epsilon")), "a positive finite number");
  const RetargetOptionInfo& step = *FindRetargetOption("passStep");
  EXPECT_FALSE(RetargetOptionInRange(step, 0.0));
  EXPECT_TRUE(RetargetOptionInRange(step, 1.0));
  EXPECT_FALSE(RetargetOptionInRange(step, 1.0001));
  EXPECT_FALSE(RetargetOptionInRange(*FindRetargetOption("passes"), 2.5));
  EXPECT_FALSE(RetargetOptionInRange(*FindRetargetOption("epsilon"), 1.0 / 0.0));
  EXPECT_TRUE(CheckRetargetOptions({}).ok());
  RetargetOptions o;
  o.mode = static_cast<RetargetMode>(7);
  EXPECT_EQ(CheckRetargetOptions(o).message(), "mode must be egocentric or baseline");
  o = {};
  o.importanceCutoff = 0.5f;
  EXPECT_EQ(CheckRetargetOptions(o).message(), "importanceCutoff must be in [0, 0.5)");
}

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

// Every option with a flag is listed by `egomap --help` (on stdout) and accepted by retarget: a bad value
// names the flag and the range before any file is read.
TEST(CliRetargetOptionFlags, RetargetAndEvalTakeEveryFlagOfTheList) {
  ASSERT_TRUE(Exists(test::CliBinary())) << "build the egomap_cli target first";
  const test::CliRun help = test::RunCli("--help");
  ASSERT_EQ(help.exitCode, 0);
  for (const RetargetOptionInfo& info : RetargetOptionInfos()) {
    if (info.flag[0] == '\0') continue;
    EXPECT_NE(help.out.find(std::string("--") + info.flag), std::string::npos) << info.flag;
  }
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> bad = {
      {"--passes 5", "retarget: --passes must be an integer from 1 to 4, not '5'"},
      {"--passes 1.5", "--passes must be an integer from 1 to 4, not '1.5'"},
      {"--epsilon -1", "--epsilon must be a positive finite number, not '-1'"},
      {"--pass-step 0", "--pass-step must be a number in (0, 1], not '0'"},
      {"--importance-cutoff 0.5", "--importance-cutoff must be a number in [0, 0.5), not '0.5'"},
      {"--mode sideways", "--mode must be egocentric or baseline, not 'sideways'"},
      {"--no-planes --no-such-flag", "unknown option --no-such-flag"},
  };
  for (const Case& c : bad) {
    const test::CliRun r =
        test::RunCli("retarget --source a.glb --target b.glb --out /nonexistent/x.glb " + c.args);
    EXPECT_EQ(r.exitCode, 1) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << ": " << r.err;
  }
  // eval: the same flags but --mode (it runs both modes).
  const test::CliRun e = test::RunCli("eval --motion m.glb --target t.glb --pass-step 2");
  EXPECT_EQ(e.exitCode, 1);
  EXPECT_NE(e.err.find("eval: --pass-step must be a number in (0, 1], not '2'"), std::string::npos)
      << e.err;
  const test::CliRun m = test::RunCli("eval --motion m.glb --target t.glb --mode baseline");
  EXPECT_EQ(m.exitCode, 1);
  EXPECT_NE(m.err.find("unknown option --mode"), std::string::npos) << m.err;
}

// eval's flags reach its egocentric runs: without the arm pair refinement the folded arms come
// out differently, and the baseline (no method options apply) not at all.
TEST(CliRetargetOptionFlags, EvalPassesTheFlagsToTheEgocentricRuns) {
  const std::string motion = test::SourcePath("assets/motions/arms_crossed.glb");
  const std::string target = test::SourcePath("assets/characters/child.glb");
  if (!Exists(motion) || !Exists(target)) GTEST_SKIP() << "shipped assets not generated";
  const auto run = [&](const std::string& flags) {
    const std::string json = test::UniqueTempPath("egomap_eval_flags.json");
    const test::CliRun r =
        test::RunCli("eval --motion " + test::ShellQuote(motion) + " --target " +
                     test::ShellQuote(target) + " --no-threejs --max-frames 12 --json " +
                     test::ShellQuote(json) + " " + flags);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return nlohmann::json::parse(test::ReadText(json), nullptr, false);
  };
  const nlohmann::json on = run("");
  const nlohmann::json off = run("--no-arm-pair --no-contact-anchor");
  ASSERT_FALSE(on.is_discarded());
  ASSERT_FALSE(off.is_discarded());
  const nlohmann::json& a = on["runs"][0]["methods"];
  const nlohmann::json& b = off["runs"][0]["methods"];
  // cpuMsPerFrame differs from run to run; the contact numbers only with the options.
  EXPECT_NE(a["egocentric"]["meanContactError"], b["egocentric"]["meanContactError"]);
  EXPECT_EQ(a["baseline"]["meanContactError"], b["baseline"]["meanContactError"]);
}

}  // namespace
}  // namespace egomap
