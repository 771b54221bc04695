// Many characters on many threads: RetargetMany gives the serial results bit for bit, and
// retargeters used concurrently from their own threads give what each gives alone. The Threads.*
// and RetargetMany.* tests are the ones the ThreadSanitizer stage runs (scripts/test.d/25-tsan.sh):
// there they also prove that no state is shared between retargeters.
#include <gtest/gtest.h>

#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retarget_many.h"
#include "egomap/retargeter.h"
#include "test_util.h"

namespace egomap {
namespace {

Character LoadCharacter(const std::string& relative) {
  auto asset = LoadAsset(test::ReadBytes(test::SourcePath(relative)));
  EXPECT_TRUE(asset.ok()) << relative << ": " << asset.message();
  if (!asset.ok()) return {};
  auto c = BuildCharacter(*asset, {});
  EXPECT_TRUE(c.ok()) << relative << ": " << c.message();
  return c.ok() ? *c : Character();
}

AnimationClip LoadClip(const std::string& relative, int maxFrames) {
  auto asset = LoadAsset(test::ReadBytes(test::SourcePath(relative)));
  EXPECT_TRUE(asset.ok() && !asset->clips.empty()) << relative;
  if (!asset.ok() || asset->clips.empty()) return {};
  AnimationClip clip = asset->clips[0];
  // Shorter clips keep the ThreadSanitizer run (5-15x slower) to seconds.
  const float end = static_cast<float>(maxFrames - 1) / clip.frameRate;
  for (Track& track : clip.tracks) {
    size_t keep = 0;
    while (keep < track.times.size() && track.times[keep] <= end + 1e-6f) ++keep;
    track.times.resize(std::max<size_t>(keep, 1));
    track.values.resize(std::max<size_t>(keep, 1));
  }
  clip.duration = std::min(clip.duration, end);
  return clip;
}

bool SameBits(const AnimationClip& a, const AnimationClip& b) {
  if (a.tracks.size() != b.tracks.size() || a.frameRate != b.frameRate) return false;
  for (size_t t = 0; t < a.tracks.size(); ++t) {
    const Track& x = a.tracks[t];
    const Track& y = b.tracks[t];
    if (x.joint != y.joint || x.path != y.path || x.values.size() != y.values.size()) return false;
    if (std::memcmp(x.values.data(), y.values.data(), x.values.size() * sizeof(x.values[0])) != 0)
      return false;
  }
  return true;
}

// Four (motion, target) pairs from the shipped assets: the motions' own skeleton is the source.
struct Cast {
  std::vector<Character> sources, targets;
  std::vector<AnimationClip> clips;
};

Cast MakeCast() {
  Cast cast;
  const char* motions[] = {"assets/motions/hands_on_belly.glb", "assets/motions/arms_crossed.glb",
                           "assets/motions/hand_over_mouth.glb", "assets/motions/clapping.glb"};
  const char* targets[] = {"assets/characters/child.glb", "assets/characters/alien.glb",
                           "assets/characters/longarms.glb", "assets/characters/bighead.glb"};
  for (int i = 0; i < 4; ++i) {
    cast.sources.push_back(LoadCharacter(motions[i]));
    cast.targets.push_back(LoadCharacter(targets[i]));
    cast.clips.push_back(LoadClip(motions[i], 12));
  }
  return cast;
}

std::vector<std::unique_ptr<Retargeter>> MakeRetargeters(const Cast& cast) {
  std::vector<std::unique_ptr<Retargeter>> out;
  for (size_t i = 0; i < cast.sources.size(); ++i) {
    auto r = Retargeter::Create(cast.sources[i], cast.targets[i], {});
    EXPECT_TRUE(r.ok()) << r.message();
    if (r.ok()) out.push_back(std::move(*r));
  }
  return out;
}

TEST(RetargetMany, SameBitsAsTheSerialLoop) {
  const Cast cast = MakeCast();
  auto serial = MakeRetargeters(cast);
  auto parallel = MakeRetargeters(cast);
  ASSERT_EQ(serial.size(), 4u);
  ASSERT_EQ(parallel.size(), 4u);
  // Retargeter 0 appears twice: its jobs must run in order on one thread.
  std::vector<RetargetJob> jobs;
  for (size_t i = 0; i < 4; ++i) jobs.push_back({parallel[i].get(), &cast.clips[i]});
  jobs.push_back({parallel[0].get(), &cast.clips[0]});
  RetargetManyOptions options;
  options.threadCount = 2;
  const std::vector<Expected<AnimationClip>> results = RetargetMany(jobs, options);
  ASSERT_EQ(results.size(), jobs.size());
  for (size_t i = 0; i < jobs.size(); ++i) {
    ASSERT_TRUE(results[i].ok()) << i << ": " << results[i].message();
    auto expected = serial[i % 4]->RetargetClip(cast.clips[i % 4]);
    ASSERT_TRUE(expected.ok()) << expected.message();
    EXPECT_EQ(results[i]->frameCount(), cast.clips[i % 4].frameCount());
    EXPECT_TRUE(SameBits(*results[i], *expected)) << "job " << i;
  }
  // Different targets give different clips: the comparison above can fail.
  EXPECT_FALSE(SameBits(*results[0], *results[1]));
}

TEST(RetargetMany, ABadJobIsItsOwnErrorAndTheOthersRun) {
  const Cast cast = MakeCast();
  auto retargeters = MakeRetargeters(cast);
  ASSERT_EQ(retargeters.size(), 4u);
  AnimationClip bad = cast.clips[2];
  bad.frameRate = 0.0f;
  std::vector<RetargetJob> jobs = {{retargeters[0].get(), &cast.clips[0]},
                                   {nullptr, &cast.clips[1]},
                                   {retargeters[1].get(), nullptr},
                                   {retargeters[2].get(), &bad},
                                   {retargeters[3].get(), &cast.clips[3]}};
  const auto results = RetargetMany(jobs, {});
  ASSERT_EQ(results.size(), 5u);
  EXPECT_TRUE(results[0].ok()) << results[0].message();
  EXPECT_EQ(results[1].message(), "retarget many: job 1 has no retargeter");
  EXPECT_EQ(results[2].message(), "retarget many: job 2 has no clip");
  EXPECT_EQ(results[3].message(), "retarget clip: frame rate must be positive");
  EXPECT_TRUE(results[4].ok()) << results[4].message();
  EXPECT_TRUE(RetargetMany(Span<const RetargetJob>(), {}).empty());
}

// Each thread drives its own retargeter frame by frame (Retarget, not RetargetClip) while the
// others run; every output equals the one computed alone beforehand.
TEST(Threads, RetargetersOnTheirOwnThreadsGiveTheirSerialResults) {
  const Cast cast = MakeCast();
  auto alone = MakeRetargeters(cast);
  auto together = MakeRetargeters(cast);
  ASSERT_EQ(together.size(), 4u);
  constexpr int kFrames = 12;
  auto run = [&](Retargeter& r, const AnimationClip& clip, std::vector<Transform>* out) {
    std::vector<Transform> in(r.source().skeleton.jointCount());
    const size_t nt = static_cast<size_t>(r.target().skeleton.jointCount());
    out->assign(nt * kFrames, Transform());
    for (int f = 0; f < kFrames; ++f) {
      if (!SampleClip(r.source().skeleton, clip, static_cast<float>(f) / clip.frameRate, in).ok())
        return false;
      if (!r.Retarget(in, Span<Transform>(out->data() + f * nt, nt)).ok()) return false;
    }
    return true;
  };
  std::vector<std::vector<Transform>> expected(4), actual(4);
  for (size_t i = 0; i < 4; ++i) ASSERT_TRUE(run(*alone[i], cast.clips[i], &expected[i]));
  std::vector<std::thread> threads;
  bool ok[4] = {false, false, false, false};
  for (size_t i = 0; i < 4; ++i)
    threads.emplace_back([&, i] { ok[i] = run(*together[i], cast.clips[i], &actual[i]); });
  for (std::thread& t : threads) t.join();
  for (size_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(ok[i]) << i;
    ASSERT_EQ(actual[i].size(), expected[i].size());
    EXPECT_EQ(std::memcmp(actual[i].data(), expected[i].data(),
                          actual[i].size() * sizeof(Transform)),
              0)
        << "retargeter " << i;
  }
}

// Characters are built on several threads at once (loading and calibration touch the static
// topology tables), each equal to the one built alone.
TEST(Threads, CharactersBuiltConcurrently) {
  const std::vector<uint8_t> bytes = test::ReadBytes(test::SourcePath("assets/characters/woman.glb"));
  auto asset = LoadAsset(bytes);
  ASSERT_TRUE(asset.ok()) << asset.message();
  auto alone = BuildCharacter(*asset, {});
  ASSERT_TRUE(alone.ok()) << alone.message();
  std::vector<Character> built(3);
  std::vector<std::thread> threads;
  for (int i = 0; i < 3; ++i)
    threads.emplace_back([&, i] {
      auto a = LoadAsset(bytes);
      if (!a.ok()) return;
      auto c = BuildCharacter(*a, {});
      if (c.ok()) built[i] = *c;
    });
  for (std::thread& t : threads) t.join();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(built[i].skeleton.jointCount(), alone->skeleton.jointCount());
    EXPECT_EQ(std::memcmp(built[i].surface.capsuleRadius.data(),
                          alone->surface.capsuleRadius.data(),
                          sizeof(float) * alone->surface.capsuleRadius.size()),
              0);
  }
}

}  // namespace
}  // namespace egomap
