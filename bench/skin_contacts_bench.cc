// Per-frame cost of the skin contact metric (core/include/egomap/skin_contacts.h): the shipped
// hands_on_belly performer onto the child's skin, on a held contact frame (both skins posed, the
// source pairs searched, the contacts measured on the target) and on the rest pose (no contact:
// the source alone is posed and searched).
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <string>

#include "egomap/character.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"
#include "egomap/skin_contacts.h"

namespace egomap {
namespace {

Asset LoadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto a = LoadAsset(bytes, {});
  return a.ok() ? *a : Asset();
}

struct SkinFixture {
  Asset motion, child;
  Character source, target;
  bool ok = false;
};

const SkinFixture& GetSkinFixture() {
  static SkinFixture fx = [] {
    SkinFixture f;
    const std::string root = EGOMAP_SOURCE_DIR;
    f.motion = LoadFile(root + "/assets/motions/hands_on_belly.glb");
    f.child = LoadFile(root + "/assets/characters/child.glb");
    auto s = BuildCharacter(f.motion, {});
    auto t = BuildCharacter(f.child, {});
    if (!s.ok() || !t.ok() || f.motion.clips.empty()) return f;
    f.source = *s;
    f.target = *t;
    f.ok = true;
    return f;
  }();
  return fx;
}

void RunSkinContacts(benchmark::State& state, float time) {
  const SkinFixture& fx = GetSkinFixture();
  if (!fx.ok) return state.SkipWithError("assets missing");
  auto evaluator = SkinContactEvaluator::Create(fx.source, &fx.motion, fx.target, &fx.child);
  auto retargeter = Retargeter::Create(fx.source, fx.target, {});
  if (!evaluator.ok() || !retargeter.ok()) return state.SkipWithError("cannot create");
  std::vector<Transform> sourceLocal(fx.source.skeleton.jointCount());
  std::vector<Transform> targetLocal(fx.target.skeleton.jointCount());
  (void)SampleClip(fx.source.skeleton, fx.motion.clips[0], time, sourceLocal);
  (void)(*retargeter)->Retarget(sourceLocal, targetLocal);
  SkinContactFrame frame;
  for (auto _ : state) {
    benchmark::DoNotOptimize(evaluator->Measure(sourceLocal, targetLocal, &frame).ok());
  }
  state.counters["contacts"] = frame.count;
}

void BM_SkinContactFrame(benchmark::State& state) { RunSkinContacts(state, 2.0f); }
void BM_SkinContactFrameNoContact(benchmark::State& state) { RunSkinContacts(state, 0.0f); }
BENCHMARK(BM_SkinContactFrame)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SkinContactFrameNoContact)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace egomap
