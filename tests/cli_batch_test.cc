// `egomap batch` end to end (cli/batch.cc): every good manifest line gives the file `egomap
// retarget` gives, bad lines are reported with their error while the others run, a second run
// skips what is done, shards split the lines without overlap, no temporary file is left.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "egomap/io.h"
#include "test_util.h"

namespace egomap {
namespace {

using test::ShellQuote;
namespace fs = std::filesystem;

class CliBatch : public ::testing::Test {
 protected:
  void SetUp() override {
    struct stat st;
    ASSERT_EQ(stat(test::CliBinary().c_str(), &st), 0)
        << test::CliBinary() << " is missing: build the egomap_cli target first";
    dir_ = test::UniqueTempPath("batch");
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    manifest_ = dir_ + "/manifest.jsonl";
    out_ = dir_ + "/out";
  }
  void TearDown() override { fs::remove_all(dir_); }

  void WriteManifest(const std::vector<std::string>& lines) {
    FILE* f = std::fopen(manifest_.c_str(), "w");
    ASSERT_NE(f, nullptr);
    for (const std::string& line : lines) std::fprintf(f, "%s\n", line.c_str());
    std::fclose(f);
  }
  test::CliRun Batch(const std::string& extra) {
    return test::RunCli("batch " + ShellQuote(manifest_) + " --out " + ShellQuote(out_) +
                        " --progress json " + extra);
  }
  // The JSON lines of a run, and its summary (the last line).
  static std::vector<nlohmann::json> Events(const std::string& out) {
    std::vector<nlohmann::json> events;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line))
      events.push_back(nlohmann::json::parse(line, nullptr, false));
    return events;
  }

  std::string dir_, manifest_, out_;
};

std::string AssetPath(const std::string& relative) { return test::SourcePath(relative); }

// Three good lines (one with options and a bvh output), four bad ones.
std::vector<std::string> MixedManifest() {
  return {
      R"({"source": ")" + AssetPath("assets/motions/hands_on_belly.glb") + R"(", "target": ")" +
          AssetPath("assets/characters/child.glb") + R"("})",
      R"({"source": ")" + AssetPath("assets/motions/arms_crossed.glb") + R"(", "target": ")" +
          AssetPath("assets/characters/alien.glb") + R"(", "out": "sub/crossed.glb", "options": {"mode": "baseline"}})",
      "not json",
      R"({"source": ")" + AssetPath("assets/motions/clapping.glb") + R"(", "target": "missing.glb"})",
      "",
      R"({"source": ")" + AssetPath("assets/motions/clapping.glb") + R"(", "target": ")" +
          AssetPath("assets/characters/woman.glb") + R"(", "options": {"passStep": 2}})",
      R"({"source": ")" + AssetPath("assets/motions/hand_over_mouth.glb") + R"(", "target": ")" +
          AssetPath("assets/characters/longarms.glb") + R"(", "format": "bvh"})",
  };
}

TEST_F(CliBatch, GoodLinesRunBadLinesAreReportedAndASecondRunSkips) {
  WriteManifest(MixedManifest());
  const test::CliRun first = Batch("--jobs 2");
  EXPECT_EQ(first.exitCode, 1) << first.err;  // some lines failed
  const auto events = Events(first.out);
  ASSERT_FALSE(events.empty()) << first.out;
  const nlohmann::json& summary = events.back();
  ASSERT_EQ(summary.value("event", ""), "summary") << first.out;
  EXPECT_EQ(summary["done"], 3);
  EXPECT_EQ(summary["failed"], 3);
  EXPECT_EQ(summary["skipped"], 0);
  EXPECT_GT(summary["frames"].get<int>(), 0);
  EXPECT_GT(summary["framesPerSecond"].get<double>(), 0.0);
  // Each bad line is reported with its line number and what is wrong.
  EXPECT_NE(first.err.find("egomap: batch: " + manifest_ + ":3: not valid JSON"),
            std::string::npos)
      << first.err;
  // A relative path is read from the manifest's folder.
  EXPECT_NE(first.err.find(manifest_ + ":4: " + dir_ + "/missing.glb: "), std::string::npos)
      << first.err;
  EXPECT_NE(first.err.find(manifest_ + ":6: retargeter: passStep must be in (0, 1]"),
            std::string::npos)
      << first.err;
  int failedEvents = 0;
  for (const auto& e : events)
    if (e.value("event", "") == "failed") {
      ++failedEvents;
      EXPECT_TRUE(e.contains("error")) << e.dump();
    }
  EXPECT_EQ(failedEvents, 3);

  // The default name is <motion stem>-<target stem>.<format>; "out" may name a sub-folder.
  EXPECT_TRUE(fs::exists(out_ + "/hands_on_belly-child.glb"));
  EXPECT_TRUE(fs::exists(out_ + "/sub/crossed.glb"));
  EXPECT_TRUE(fs::exists(out_ + "/hand_over_mouth-longarms.bvh"));
  EXPECT_FALSE(fs::exists(out_ + "/clapping-woman.glb"));
  for (const auto& entry : fs::recursive_directory_iterator(out_))
    EXPECT_EQ(entry.path().extension().string().find(".tmp"), std::string::npos) << entry.path();

  // The bvh loads back with the target's joints and the motion's frames.
  auto bvh = LoadAsset(test::ReadBytes(out_ + "/hand_over_mouth-longarms.bvh"));
  ASSERT_TRUE(bvh.ok()) << bvh.message();
  ASSERT_EQ(bvh->clips.size(), 1u);
  auto motion = LoadAsset(test::ReadBytes(AssetPath("assets/motions/hand_over_mouth.glb")));
  ASSERT_TRUE(motion.ok());
  EXPECT_EQ(bvh->clips[0].frameCount(), motion->clips[0].frameCount());

  // A second run redoes nothing: the three done outputs are skipped, bytes unchanged.
  const std::vector<uint8_t> before = test::ReadBytes(out_ + "/hands_on_belly-child.glb");
  const test::CliRun second = Batch("--jobs 2");
  const auto again = Events(second.out);
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again.back()["done"], 0) << second.out;
  EXPECT_EQ(again.back()["skipped"], 3);
  EXPECT_EQ(again.back()["failed"], 3);
  EXPECT_TRUE(test::ReadBytes(out_ + "/hands_on_belly-child.glb") == before);
}

TEST_F(CliBatch, OutputIsWhatRetargetWrites) {
  WriteManifest({R"({"source": ")" + AssetPath("assets/motions/hands_on_belly.glb") +
                 R"(", "target": ")" + AssetPath("assets/characters/child.glb") +
                 R"(", "out": "a.glb", "options": {"importanceCutoff": 0, "armPair": false}})"});
  const test::CliRun r = Batch("");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string single = dir_ + "/single.glb";
  const test::CliRun s = test::RunCli(
      "retarget --source " + ShellQuote(AssetPath("assets/motions/hands_on_belly.glb")) +
      " --target " + ShellQuote(AssetPath("assets/characters/child.glb")) +
      " --importance-cutoff 0 --no-arm-pair --out " + ShellQuote(single));
  ASSERT_EQ(s.exitCode, 0) << s.err;
  const std::vector<uint8_t> a = test::ReadBytes(out_ + "/a.glb");
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == test::ReadBytes(single));
  // With the defaults the output differs: the options reached the retargeter.
  WriteManifest({R"({"source": ")" + AssetPath("assets/motions/hands_on_belly.glb") +
                 R"(", "target": ")" + AssetPath("assets/characters/child.glb") +
                 R"(", "out": "b.glb"})"});
  ASSERT_EQ(Batch("").exitCode, 0);
  EXPECT_FALSE(test::ReadBytes(out_ + "/b.glb") == a);
}

TEST_F(CliBatch, ShardsSplitTheLinesWithoutOverlap) {
  std::vector<std::string> lines;
  const char* motions[] = {"hands_on_belly", "arms_crossed", "clapping", "hands_on_hips",
                           "hand_over_mouth"};
  for (const char* m : motions)
    lines.push_back(R"({"source": ")" + AssetPath(std::string("assets/motions/") + m + ".glb") +
                    R"(", "target": ")" + AssetPath("assets/characters/bighead.glb") +
                    R"(", "options": {"mode": "baseline"}})");
  WriteManifest(lines);
  int done = 0;
  for (int k = 0; k < 2; ++k) {
    const test::CliRun r = Batch("--jobs 1 --shard " + std::to_string(k) + "/2");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto events = Events(r.out);
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back()["done"], k == 0 ? 3 : 2);  // lines 1,3,5 and 2,4
    EXPECT_EQ(events.back()["skipped"], 0);  // shard 1 did not redo shard 0's lines
    done += events.back()["done"].get<int>();
  }
  EXPECT_EQ(done, 5);
  const test::CliRun all = Batch("");
  ASSERT_EQ(all.exitCode, 0) << all.err;
  EXPECT_EQ(Events(all.out).back()["skipped"], 5);
}

TEST_F(CliBatch, BadArgumentsAreErrors) {
  WriteManifest({});
  for (const char* extra : {"--shard 2/2", "--shard 1", "--jobs 0", "--progress loud"}) {
    const test::CliRun r = Batch(extra);
    EXPECT_EQ(r.exitCode, 1) << extra;
    EXPECT_NE(r.err.find("egomap: batch: --"), std::string::npos) << extra << ": " << r.err;
  }
  const test::CliRun missing =
      test::RunCli("batch " + ShellQuote(dir_ + "/none.jsonl") + " --out " + ShellQuote(out_));
  EXPECT_EQ(missing.exitCode, 1);
  EXPECT_NE(missing.err.find("none.jsonl"), std::string::npos) << missing.err;
}

TEST_F(CliBatch, ProgressBarOnRequest) {
  WriteManifest({R"({"source": ")" + AssetPath("assets/motions/clapping.glb") + R"(", "target": ")" +
                 AssetPath("assets/characters/child.glb") + R"(", "options": {"mode": "baseline"}})"});
  const test::CliRun r = test::RunCli("batch " + ShellQuote(manifest_) + " --out " +
                                      ShellQuote(out_) + " --progress bar");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("[##############################] 1/1"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 done, 0 failed, 0 skipped"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace egomap
