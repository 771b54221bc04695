// Helpers shared by the tests.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/status.h"

namespace egomap::test {

// ../shared/data path of a file, e.g. SharedData("motions/cmu_01_01_cgspeed_assimp.bvh").
std::string SharedData(const std::string& relative);
bool HaveSharedData();
std::string SourcePath(const std::string& relative);  // inside the repository
std::vector<uint8_t> ReadBytes(const std::string& path);
std::string ReadText(const std::string& path);
// LoadAsset of a file named by its path (the name in messages); a failed load is a test failure
// and gives an empty Asset.
Asset LoadFile(const std::string& path);
// A path in a temporary folder private to this test process (ctest -j runs tests of one binary
// in parallel processes: fixed names would collide).
std::string UniqueTempPath(const std::string& name);

// The egomap program of this build, a shell-quoted string, and one run of the program with its
// exit code, stdout and stderr (for the CLI tests).
std::string CliBinary();
std::string ShellQuote(const std::string& s);
struct CliRun {
  int exitCode = -1;
  std::string out;
  std::string err;
};
CliRun RunCli(const std::string& args);

}  // namespace egomap::test

// Skips the current test with a message when ../shared is absent.
#define EGOMAP_REQUIRE_SHARED_DATA()                                              \
  do {                                                                            \
    if (!::egomap::test::HaveSharedData())                                        \
      GTEST_SKIP() << "../shared/data is absent: test needs third-party data";    \
  } while (0)

#define EXPECT_OK(expr)                                     \
  do {                                                      \
    auto&& egomap_s_ = (expr);                              \
    EXPECT_TRUE(egomap_s_.ok()) << egomap_s_.message();     \
  } while (0)
#define ASSERT_OK(expr)                                     \
  do {                                                      \
    auto&& egomap_s_ = (expr);                              \
    ASSERT_TRUE(egomap_s_.ok()) << egomap_s_.message();     \
  } while (0)

namespace egomap::test {

// A synthetic skeleton-only humanoid with VRM joint names, facing +Z, feet on y = 0.
// `scale` scales every length; `armDownDegrees` lowers the arms from a T-pose (A-pose) by turning
// the upperArm joints' rest rotation; `jointAxisTwist` turns every joint's rest frame about its
// bone (so joint axes differ from another rig) while keeping the same rest positions.
struct SyntheticHumanoidOptions {
  float scale = 1.0f;
  float armDownDegrees = 0.0f;
  float jointAxisTwistDegrees = 0.0f;
  float armLengthFactor = 1.0f;
  float legLengthFactor = 1.0f;
  bool withTwistBones = false;  // adds leftUpperArmTwist between upperArm and lowerArm
};
Asset MakeSyntheticHumanoid(const SyntheticHumanoidOptions& options = {});

}  // namespace egomap::test
