// `egomap calibrate` end to end: runs the built binary (cli/calibrate.cc) and reads its JSON back.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "egomap/body_surface.h"
#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

std::string CalibrateBinary() { return test::CliBinary(); }

using CalibrateRun = test::CliRun;
using test::ShellQuote;
CalibrateRun RunCalibrate(const std::string& args) { return test::RunCli("calibrate " + args); }

class CliCalibrate : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(CalibrateBinary().c_str(), &st), 0)
        << CalibrateBinary() << " is missing: build the egomap_cli target first";
    child_ = test::SourcePath("assets/characters/child.glb");
    if (stat(child_.c_str(), &st) != 0) GTEST_SKIP() << child_ << " not generated yet";
  }
  std::string child_;
};

TEST_F(CliCalibrate, WritesTheSkinCalibrationOfACharacter) {
  const CalibrateRun r = RunCalibrate(ShellQuote(child_));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Expected<BodySurfaceCalibration> c = ParseCalibrationJson(r.out);
  ASSERT_OK(c);
  EXPECT_EQ(c->source, "skin");
  // Table 1 child: UAR 5 cm, LLR 5 cm.
  EXPECT_NEAR(c->capsuleRadius[Index(LimbSegment::kLeftUpperArm)], 0.05f, 0.005f);
  EXPECT_NEAR(c->capsuleRadius[Index(LimbSegment::kRightLowerLeg)], 0.05f, 0.005f);
}

TEST_F(CliCalibrate, OutFileAndCalibrationOverride) {
  const std::string outPath = test::UniqueTempPath("egomap_calibrate_out.json");
  CalibrateRun r = RunCalibrate(ShellQuote(child_) + " --out " + ShellQuote(outPath));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out, "");
  Expected<BodySurfaceCalibration> written = ParseCalibrationJson(test::ReadText(outPath));
  ASSERT_OK(written);
  // Fed back as --calibration it wins and comes out unchanged but for the source.
  r = RunCalibrate(ShellQuote(child_) + " --calibration " + ShellQuote(outPath));
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Expected<BodySurfaceCalibration> again = ParseCalibrationJson(r.out);
  ASSERT_OK(again);
  EXPECT_EQ(again->source, "file");
  for (int s = 0; s < kLimbSegmentCount; ++s)
    EXPECT_EQ(again->capsuleRadius[s], written->capsuleRadius[s]);
  for (int v = 0; v < kTrunkVertexCount; ++v)
    EXPECT_EQ(again->vertexOffsetCanonical[v], written->vertexOffsetCanonical[v]);
  std::remove(outPath.c_str());
}

TEST_F(CliCalibrate, BadInputsFailWithAMessage) {
  const std::string badPath = test::UniqueTempPath("egomap_calibrate_bad.json");
  FILE* f = std::fopen(badPath.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("{\"capsuleRadius\": {}}", f);
  std::fclose(f);
  CalibrateRun r = RunCalibrate(ShellQuote(child_) + " --calibration " + ShellQuote(badPath));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("capsuleRadius.leftUpperArm is missing"), std::string::npos) << r.err;
  std::remove(badPath.c_str());
  r = RunCalibrate("/nonexistent/file.glb");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("/nonexistent/file.glb"), std::string::npos) << r.err;
  r = RunCalibrate(ShellQuote(child_) + " --colour red");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("unknown option --colour"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace egomap
