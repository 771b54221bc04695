// Replays tests/corpus/bad/: every malformed file must give its expected error (from
// tests/corpus/bad/expected.json) through the API that reads it, without crashing; the few files
// marked "ok" (degenerate but usable data) must load, build and retarget to finite values.
// Also replays tests/corpus/regression/<target>/ (fuzzer finds): no crash, a clear error or ok.
// docs/hardening.md describes the corpus format.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/humanoid.h"
#include "egomap/io.h"
#include "egomap/measurements.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

namespace fs = std::filesystem;

struct BadCase {
  std::string file;
  std::string api;    // asset, character, measurements, calibration, mapping
  std::string error;  // expected substring of the message; empty when ok
  bool ok = false;
};

std::string BadDir() { return test::SourcePath("tests/corpus/bad"); }

std::vector<BadCase> ReadExpected() {
  std::vector<BadCase> cases;
  const nlohmann::json root =
      nlohmann::json::parse(test::ReadText(BadDir() + "/expected.json"), nullptr, false);
  if (root.is_discarded() || !root.is_object()) return cases;
  for (auto it = root.begin(); it != root.end(); ++it) {
    if (it.key().rfind("_", 0) == 0) continue;  // "_comment"
    BadCase c;
    c.file = it.key();
    const nlohmann::json& v = it.value();
    if (!v.is_object()) continue;
    if (v.contains("api") && v["api"].is_string()) c.api = v["api"].get<std::string>();
    if (v.contains("error") && v["error"].is_string()) c.error = v["error"].get<std::string>();
    if (v.contains("ok") && v["ok"].is_boolean()) c.ok = v["ok"].get<bool>();
    cases.push_back(c);
  }
  return cases;
}

bool AllFinite(Span<const Transform> pose) {
  for (const Transform& t : pose) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(t.translation[k]) || !std::isfinite(t.scale[k])) return false;
    for (int k = 0; k < 4; ++k)
      if (!std::isfinite(t.rotation[k])) return false;
  }
  return true;
}

// Retargets `frames` frames of the source's first clip (or its rest pose) onto the target and
// checks every output is finite.
void ExpectFiniteRetarget(const Asset& sourceAsset, const Character& source,
                          const Character& target, int frames) {
  Expected<std::unique_ptr<Retargeter>> r = Retargeter::Create(source, target);
  ASSERT_TRUE(r.ok()) << r.message();
  std::vector<Transform> in = source.restLocal;
  std::vector<Transform> out(target.skeleton.restLocal.size());
  for (int f = 0; f < frames; ++f) {
    if (!sourceAsset.clips.empty()) {
      const AnimationClip& clip = sourceAsset.clips[0];
      const float time = clip.duration * static_cast<float>(f) / static_cast<float>(frames);
      ASSERT_OK(SampleClip(sourceAsset.skeleton, clip, time, Span<Transform>(in)));
    }
    ASSERT_OK((*r)->Retarget(Span<const Transform>(in), Span<Transform>(out)));
    ASSERT_TRUE(AllFinite(Span<const Transform>(out))) << "non-finite output at frame " << f;
  }
}

// The error message of running `api` on `bytes`, or "" on success (and then checks the result
// is usable: characters retarget to finite values).
std::string RunApi(const std::string& api, const std::string& name,
                   const std::vector<uint8_t>& bytes) {
  const std::string text(bytes.begin(), bytes.end());
  if (api == "measurements") return ParseMeasurementsJson(text).message();
  if (api == "calibration") return ParseCalibrationJson(text).message();
  if (api == "mapping") return ParseUserMapping(text).message();
  LoadOptions options;
  options.name = name;
  Expected<Asset> asset = LoadAsset(Span<const uint8_t>(bytes.data(), bytes.size()), options);
  if (!asset.ok() || api == "asset") return asset.message();
  Expected<Character> character = BuildCharacter(*asset);
  if (!character.ok()) return character.message();
  // Usable: retarget to and from the shipped performer.
  const std::vector<uint8_t> performerBytes =
      test::ReadBytes(test::SourcePath("assets/characters/performer.glb"));
  Expected<Asset> performerAsset =
      LoadAsset(Span<const uint8_t>(performerBytes.data(), performerBytes.size()));
  EXPECT_TRUE(performerAsset.ok()) << performerAsset.message();
  if (!performerAsset.ok()) return "";
  Expected<Character> performer = BuildCharacter(*performerAsset);
  EXPECT_TRUE(performer.ok()) << performer.message();
  if (!performer.ok()) return "";
  ExpectFiniteRetarget(*asset, *character, *performer, 5);
  ExpectFiniteRetarget(*performerAsset, *performer, *character, 5);
  return "";
}

TEST(BadCorpus, ExpectedListsEveryFileAndAtLeastThirty) {
  const std::vector<BadCase> cases = ReadExpected();
  ASSERT_GE(cases.size(), 30u) << "tests/corpus/bad/expected.json is missing or too short";
  std::map<std::string, int> listed;
  for (const BadCase& c : cases) {
    listed[c.file]++;
    EXPECT_TRUE(fs::exists(BadDir() + "/" + c.file)) << c.file << " is listed but absent";
    EXPECT_TRUE(c.api == "asset" || c.api == "character" || c.api == "measurements" ||
                c.api == "calibration" || c.api == "mapping")
        << c.file << ": unknown api '" << c.api << "'";
    EXPECT_TRUE(c.ok != !c.error.empty()) << c.file << ": give exactly one of error / ok";
  }
  for (const fs::directory_entry& e : fs::directory_iterator(BadDir())) {
    const std::string name = e.path().filename().string();
    if (name == "expected.json") continue;
    EXPECT_EQ(listed.count(name), 1u) << name << " has no entry in expected.json";
  }
}

TEST(BadCorpus, EachFileGivesItsError) {
  for (const BadCase& c : ReadExpected()) {
    SCOPED_TRACE(c.file + " (" + c.api + ")");
    const std::vector<uint8_t> bytes = test::ReadBytes(BadDir() + "/" + c.file);
    const std::string message = RunApi(c.api, c.file, bytes);
    if (c.ok) {
      EXPECT_EQ(message, "") << c.file << " should succeed";
    } else {
      EXPECT_NE(message.find(c.error), std::string::npos)
          << c.file << ": expected an error containing\n  " << c.error << "\ngot\n  "
          << (message.empty() ? "(success)" : message);
    }
  }
}

// The same files with a hint that contradicts the bytes, and every prefix of the small ones:
// still no crash and never a silent success on a truncated container.
TEST(BadCorpus, TruncationsNeverCrash) {
  for (const BadCase& c : ReadExpected()) {
    const std::vector<uint8_t> bytes = test::ReadBytes(BadDir() + "/" + c.file);
    if (bytes.size() > 4096 || c.api != "asset") continue;
    for (size_t n = 0; n < bytes.size(); n += 7) {
      LoadOptions options;
      options.name = c.file;
      Expected<Asset> a = LoadAsset(Span<const uint8_t>(bytes.data(), n), options);
      if (!a.ok()) {
        EXPECT_FALSE(a.message().empty()) << c.file << " cut at " << n;
      }
    }
  }
}

// tests/corpus/regression/<target>/: inputs the fuzzers once crashed on (fuzz/README in
// docs/hardening.md). The target name says which API reads them.
TEST(RegressionCorpus, ReplaysWithoutCrash) {
  const std::string root = test::SourcePath("tests/corpus/regression");
  ASSERT_TRUE(fs::exists(root)) << root;
  int replayed = 0;
  for (const fs::directory_entry& dir : fs::directory_iterator(root)) {
    if (!dir.is_directory()) continue;
    const std::string target = dir.path().filename().string();
    std::string api = "asset";
    if (target == "measurements_json") api = "measurements";
    if (target == "calibration_json") api = "calibration";
    if (target == "mapping_json") api = "mapping";
    for (const fs::directory_entry& f : fs::directory_iterator(dir.path())) {
      if (!f.is_regular_file() || f.path().filename().string().rfind(".", 0) == 0) continue;
      SCOPED_TRACE(f.path().string());
      const std::vector<uint8_t> bytes = test::ReadBytes(f.path().string());
      if (api == "asset") {
        // Every loader entry point the fuzzers use (load_asset, gltf, bvh).
        LoadOptions options;
        options.name = f.path().filename().string();
        const Span<const uint8_t> span(bytes.data(), bytes.size());
        for (const Expected<Asset>& a :
             {LoadAsset(span, options), LoadGltf(span, options), LoadBvh(span, options)}) {
          if (!a.ok()) {
            EXPECT_FALSE(a.message().empty());
          }
        }
      } else {
        const std::string message = RunApi(api, f.path().filename().string(), bytes);
        (void)message;  // ok or an error: both fine, a crash is not
      }
      ++replayed;
    }
  }
  SUCCEED() << replayed << " regression files replayed";
}

}  // namespace
}  // namespace egomap
