// Many characters on all cores: RetargetMany of 8 (retargeter, clip) jobs, shipped contact motions
// onto shipped characters, on 1 and 2 threads (wall time), and the speed-up as one ratio measured
// in one run (BM_RetargetManySpeedup: each iteration times the serial and the 2-thread call back to
// back, so both see the same machine load). docs/RESULTS.md "Many characters".
#include <benchmark/benchmark.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retarget_many.h"
#include "egomap/retargeter.h"

namespace egomap {
namespace {

struct ManyFixture {
  std::vector<Character> sources, targets;
  std::vector<AnimationClip> clips;
  std::vector<std::unique_ptr<Retargeter>> retargeters;
  std::vector<RetargetJob> jobs;
  int frames = 0;
  bool ok = false;
};

Asset LoadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto a = LoadAsset(bytes, {});
  return a.ok() ? *a : Asset();
}

ManyFixture& GetManyFixture() {
  static ManyFixture fx = [] {
    ManyFixture f;
    const std::string root = std::string(EGOMAP_SOURCE_DIR) + "/assets/";
    const char* motions[] = {"hands_on_belly", "arms_crossed", "hand_over_mouth", "clapping"};
    const char* targets[] = {"child", "alien"};
    for (const char* m : motions) {
      for (const char* t : targets) {
        Asset motion = LoadFile(root + "motions/" + m + ".glb");
        Asset target = LoadFile(root + "characters/" + t + ".glb");
        auto s = BuildCharacter(motion, {});
        auto c = BuildCharacter(target, {});
        if (motion.clips.empty() || !s.ok() || !c.ok()) return f;
        f.sources.push_back(*s);
        f.targets.push_back(*c);
        f.clips.push_back(motion.clips[0]);
      }
    }
    for (size_t i = 0; i < f.clips.size(); ++i) {
      auto r = Retargeter::Create(f.sources[i], f.targets[i], {});
      if (!r.ok()) return f;
      f.retargeters.push_back(std::move(*r));
      f.frames += f.clips[i].frameCount();
    }
    for (size_t i = 0; i < f.clips.size(); ++i)
      f.jobs.push_back({f.retargeters[i].get(), &f.clips[i]});
    f.ok = true;
    return f;
  }();
  return fx;
}

void BM_RetargetMany(benchmark::State& state) {
  ManyFixture& fx = GetManyFixture();
  if (!fx.ok) {
    state.SkipWithError("shipped assets missing");
    return;
  }
  RetargetManyOptions options;
  options.threadCount = static_cast<int>(state.range(0));
  for (auto _ : state) {
    auto results = RetargetMany(fx.jobs, options);
    benchmark::DoNotOptimize(results);
  }
  // items/s: frames per second of wall time over all threads.
  state.SetItemsProcessed(state.iterations() * fx.frames);
  state.counters["jobs"] = static_cast<double>(fx.jobs.size());
  state.counters["frames"] = fx.frames;
}
BENCHMARK(BM_RetargetMany)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(
    benchmark::kMillisecond);

void BM_RetargetManySpeedup(benchmark::State& state) {
  ManyFixture& fx = GetManyFixture();
  if (!fx.ok) {
    state.SkipWithError("shipped assets missing");
    return;
  }
  using Clock = std::chrono::steady_clock;
  double serialSeconds = 0.0, parallelSeconds = 0.0;
  RetargetManyOptions one, two;
  one.threadCount = 1;
  two.threadCount = 2;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    auto serial = RetargetMany(fx.jobs, one);
    const auto t1 = Clock::now();
    auto parallel = RetargetMany(fx.jobs, two);
    const auto t2 = Clock::now();
    benchmark::DoNotOptimize(serial);
    benchmark::DoNotOptimize(parallel);
    serialSeconds += std::chrono::duration<double>(t1 - t0).count();
    parallelSeconds += std::chrono::duration<double>(t2 - t1).count();
  }
  state.counters["speedup"] = parallelSeconds > 0 ? serialSeconds / parallelSeconds : 0.0;
  state.counters["serial_ms"] = 1e3 * serialSeconds / static_cast<double>(state.iterations());
  state.counters["two_threads_ms"] = 1e3 * parallelSeconds / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RetargetManySpeedup)->UseRealTime()->Unit(benchmark::kMillisecond);

// Cost against the number of characters: N retargeters (the 8 pairs above, cycled) each retarget
// one frame, one after the other on one thread, as a crowd does every frame (no threads: this
// is the per-character cost, and whether it stays flat when N retargeters' buffers no longer fit
// in the caches).
void BM_RetargetCrowd(benchmark::State& state) {
  ManyFixture& fx = GetManyFixture();
  if (!fx.ok) {
    state.SkipWithError("shipped assets missing");
    return;
  }
  const int n = static_cast<int>(state.range(0));
  std::vector<std::unique_ptr<Retargeter>> crowd;
  std::vector<std::vector<Transform>> in, out;
  for (int i = 0; i < n; ++i) {
    const size_t pair = static_cast<size_t>(i) % fx.clips.size();
    auto r = Retargeter::Create(fx.sources[pair], fx.targets[pair], {});
    if (!r.ok()) {
      state.SkipWithError(r.message().c_str());
      return;
    }
    in.emplace_back(fx.sources[pair].skeleton.jointCount());
    out.emplace_back(fx.targets[pair].skeleton.jointCount());
    // Each character at its own frame of its clip (sampled once: the sampling is not timed).
    const AnimationClip& clip = fx.clips[pair];
    const float t = static_cast<float>((7 * i) % clip.frameCount()) / clip.frameRate;
    if (!SampleClip(fx.sources[pair].skeleton, clip, t, in.back()).ok()) {
      state.SkipWithError("SampleClip failed");
      return;
    }
    crowd.push_back(std::move(*r));
  }
  for (auto _ : state) {
    for (int i = 0; i < n; ++i) {
      Status st = crowd[i]->Retarget(in[i], out[i]);
      benchmark::DoNotOptimize(st);
    }
  }
  state.SetComplexityN(n);
  state.SetItemsProcessed(state.iterations() * n);  // character frames per second
  state.counters["characters"] = n;
}
BENCHMARK(BM_RetargetCrowd)->Arg(1)->Arg(10)->Arg(50)->Arg(200)->Complexity();

}  // namespace
}  // namespace egomap
