// `egomap character` and `egomap assets` end to end: the built binary (cli/character.cc)
// gives the committed character bytes from the committed measurements, and names the bad key.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <string>

#include "test_util.h"

namespace egomap {
namespace {

using test::ShellQuote;

class CliCharacter : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(test::CliBinary().c_str(), &st), 0)
        << test::CliBinary() << " is missing: build the egomap_cli target first";
  }
};

TEST_F(CliCharacter, CommittedMeasurementsGiveTheCommittedCharacter) {
  for (const char* name : {"child", "bighead"}) {
    SCOPED_TRACE(name);
    // --out's base name is the character name (it sets the colour), as in assets/README.md; the
    // folder is per test process.
    const std::string outPath = test::UniqueTempPath(std::string(name) + ".glb");
    const test::CliRun r = test::RunCli(
        "character --measurements " +
        ShellQuote(test::SourcePath(std::string("assets/measurements/") + name + ".json")) +
        " --out " + ShellQuote(outPath));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::vector<uint8_t> got = test::ReadBytes(outPath);
    const std::vector<uint8_t> want =
        test::ReadBytes(test::SourcePath(std::string("assets/characters/") + name + ".glb"));
    ASSERT_FALSE(want.empty());
    EXPECT_TRUE(got == want) << outPath << " differs from assets/characters/" << name << ".glb";
    std::remove(outPath.c_str());
  }
}

TEST_F(CliCharacter, BadMeasurementsNameTheKey) {
  const std::string in = test::UniqueTempPath("egomap_character_bad.json");
  const std::string out = test::UniqueTempPath("egomap_character_bad.glb");
  FILE* f = std::fopen(in.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs(R"({"height": 1.75, "armLength": 0.58, "upperArmRadius": 0, "lowerArmRadius": 0.035,
                 "legLength": 0.84, "upperLegRadius": 0.075, "lowerLegRadius": 0.05,
                 "bellyThickness": 0.22})",
             f);
  std::fclose(f);
  const test::CliRun r =
      test::RunCli("character --measurements " + ShellQuote(in) + " --out " + ShellQuote(out));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("upperArmRadius"), std::string::npos) << r.err;
  struct stat st;
  EXPECT_NE(stat(out.c_str(), &st), 0) << "no file is written on error";
  const test::CliRun usage = test::RunCli("character --out " + ShellQuote(out));
  EXPECT_NE(usage.exitCode, 0);
  EXPECT_NE(usage.err.find("--measurements"), std::string::npos) << usage.err;
  std::remove(in.c_str());
}

}  // namespace
}  // namespace egomap
