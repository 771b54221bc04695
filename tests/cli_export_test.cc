// `egomap retarget` output formats, .gltf with its files, and the CLI conventions (--help per
// command, --version, eval on the source's own clip) end to end on the built binary.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <dirent.h>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

bool Exists(const std::string& path) {
  struct stat st;
  return stat(path.c_str(), &st) == 0;
}

std::string Q(const std::string& s) { return test::ShellQuote(s); }

int CountFiles(const std::string& dir) {
  int n = 0;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d)) n += e->d_name[0] != '.';
    closedir(d);
  }
  return n;
}

class CliExport : public ::testing::Test {
 protected:
  void SetUp() override {
    motion_ = test::SourcePath("assets/motions/hand_over_mouth.glb");
    target_ = test::SourcePath("assets/characters/child.glb");
    if (!Exists(motion_) || !Exists(target_)) GTEST_SKIP() << "shipped assets not generated";
    dir_ = test::UniqueTempPath("egomap_export");
    ASSERT_EQ(std::system(("rm -rf " + Q(dir_) + " && mkdir -p " + Q(dir_)).c_str()), 0);
  }
  test::CliRun Retarget(const std::string& target, const std::string& out,
                        const std::string& extra = "") {
    return test::RunCli("retarget --source " + Q(motion_) + " --target " + Q(target) + " --out " +
                        Q(out) + " " + extra);
  }
  std::string motion_, target_, dir_;
};

TEST_F(CliExport, UnknownExtensionWritesNothing) {
  test::CliRun r = Retarget(target_, dir_ + "/out.fbx");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("unknown output extension '.fbx'"), std::string::npos) << r.err;
  r = Retarget(target_, dir_ + "/out.vrm");  // the child is not a VRM
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("a .vrm output needs a VRM target"), std::string::npos) << r.err;
  EXPECT_EQ(CountFiles(dir_), 0);  // no output, no temporary file
}

TEST_F(CliExport, EveryFormatLoadsBack) {
  ASSERT_EQ(Retarget(target_, dir_ + "/a.glb").exitCode, 0);
  ASSERT_EQ(Retarget(target_, dir_ + "/b.gltf").exitCode, 0);
  ASSERT_EQ(Retarget(target_, dir_ + "/c.bvh").exitCode, 0);
  ASSERT_EQ(Retarget(target_, dir_ + "/d.vrma").exitCode, 0);
  ASSERT_EQ(Retarget(target_, dir_ + "/e.glb", "--animation-only").exitCode, 0);
  EXPECT_TRUE(Exists(dir_ + "/b.bin"));
  EXPECT_EQ(CountFiles(dir_), 6);
  // The .gltf reads its .bin from beside it; the glb and the gltf give the same character.
  test::CliRun a = test::RunCli("info " + Q(dir_ + "/a.glb"));
  test::CliRun b = test::RunCli("info " + Q(dir_ + "/b.gltf"));
  ASSERT_EQ(a.exitCode, 0) << a.err;
  ASSERT_EQ(b.exitCode, 0) << b.err;
  // The same report but for the file name.
  const std::string fileA = "\"" + dir_ + "/a.glb\"", fileB = "\"" + dir_ + "/b.gltf\"";
  std::string outB = b.out;
  ASSERT_NE(outB.find(fileB), std::string::npos);
  outB.replace(outB.find(fileB), fileB.size(), fileA);
  EXPECT_EQ(a.out, outB);
  Expected<Asset> bvh = LoadAsset(test::ReadBytes(dir_ + "/c.bvh"));
  ASSERT_OK(bvh);
  EXPECT_EQ(bvh->format, Format::kBvh);
  ASSERT_EQ(bvh->clips.size(), 1u);
  Expected<Asset> vrma = LoadAsset(test::ReadBytes(dir_ + "/d.vrma"));
  ASSERT_OK(vrma);
  EXPECT_EQ(vrma->format, Format::kVrma);
  Expected<Asset> only = LoadAsset(test::ReadBytes(dir_ + "/e.glb"));
  ASSERT_OK(only);
  EXPECT_TRUE(only->meshes.empty());
  EXPECT_EQ(only->clips.size(), 1u);
  // A .gltf target with its buffer beside it retargets like the .glb.
  ASSERT_EQ(Retarget(dir_ + "/b.gltf", dir_ + "/f.glb").exitCode, 0);
  Expected<Asset> f = LoadAsset(test::ReadBytes(dir_ + "/f.glb"));
  ASSERT_OK(f);
  EXPECT_FALSE(f->meshes.empty());
}

TEST_F(CliExport, VrmTargetWritesVrm) {
  EGOMAP_REQUIRE_SHARED_DATA();
  const std::string vrm = test::SharedData("characters/vrmc_isBinary_Overrides.vrm");
  test::CliRun r = Retarget(vrm, dir_ + "/v.vrm");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  Expected<Asset> back = LoadAsset(test::ReadBytes(dir_ + "/v.vrm"));
  ASSERT_OK(back);
  EXPECT_EQ(back->format, Format::kVrm);
  EXPECT_TRUE(back->hasHumanoidHint);
}

TEST(CliConventions, HelpPerCommandAndVersion) {
  for (const char* command : {"info", "retarget", "character", "assets", "calibrate", "eval"}) {
    test::CliRun r = test::RunCli(std::string(command) + " --help");
    EXPECT_EQ(r.exitCode, 0) << command << ": " << r.err;
    EXPECT_NE(r.out.find(std::string("  ") + command), std::string::npos) << r.out;
    EXPECT_EQ(r.out.find("commands:"), std::string::npos) << "only that command's usage";
  }
  test::CliRun v = test::RunCli("--version");
  EXPECT_EQ(v.exitCode, 0);
  EXPECT_EQ(v.out.rfind("egomap ", 0), 0u) << v.out;
}

TEST(CliConventions, EvalTakesTheSourcesOwnClip) {
  const std::string source = test::SourcePath("assets/motions/hands_on_belly.glb");
  const std::string target = test::SourcePath("assets/characters/child.glb");
  if (!Exists(source) || !Exists(target)) GTEST_SKIP() << "shipped assets not generated";
  test::CliRun r = test::RunCli("eval --source " + Q(source) + " --target " + Q(target) +
                                " --no-threejs --max-frames 8");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("egocentric"), std::string::npos) << r.out;
}

// A file that cannot be read or parsed is named once, on one line, by every command that loads it.
TEST(CliConventions, ABadInputFileIsNamedOnce) {
  const std::string target = test::SourcePath("assets/characters/child.glb");
  if (!Exists(target)) GTEST_SKIP() << "shipped assets not generated";
  const std::string missing = test::UniqueTempPath("egomap_missing.glb");
  const std::string bad = test::UniqueTempPath("egomap_not_a_model.glb");
  ASSERT_EQ(std::system(("printf 'garbage' > " + Q(bad)).c_str()), 0);
  const std::string out = test::UniqueTempPath("egomap_named_once.glb");
  struct Case {
    std::string command, file, message;
  };
  const std::vector<Case> cases = {
      {"eval --no-threejs --source " + Q(missing) + " --target " + Q(target), missing,
       "cannot open the file"},
      {"retarget --source " + Q(bad) + " --target " + Q(target) + " --out " + Q(out), bad,
       "unrecognised format"},
      {"retarget --source " + Q(target) + " --target " + Q(missing) + " --out " + Q(out), missing,
       "cannot open the file"},
      {"info " + Q(bad), bad, "unrecognised format"},
      {"calibrate " + Q(missing), missing, "cannot open the file"},
  };
  for (const Case& c : cases) {
    test::CliRun r = test::RunCli(c.command);
    EXPECT_EQ(r.exitCode, 1) << c.command;
    const size_t at = r.err.find(c.file + ": ");
    ASSERT_NE(at, std::string::npos) << c.command << ": " << r.err;
    EXPECT_EQ(r.err.find(c.file, at + 1), std::string::npos) << "named twice: " << r.err;
    EXPECT_EQ(r.err.substr(at + c.file.size() + 2, c.message.size()), c.message) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_FALSE(Exists(out)) << c.command;
  }
  std::remove(bad.c_str());
}

}  // namespace
}  // namespace egomap
