// Per-frame cost of the retargeter: baseline and egocentric, and the stages
// of the egocentric mode, on the shipped performer -> child pair.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <string>

#include "engine/base_retarget.h"
#include "egomap/character.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "engine/egocentric_planes.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace egomap {
namespace {

struct Fixture {
  Character source, target;
  AnimationClip clip;
  bool ok = false;
};

Asset Load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto a = LoadAsset(bytes, {});
  return a.ok() ? *a : Asset();
}

const Fixture& GetFixture() {
  static Fixture fx = [] {
    Fixture f;
    const std::string root = EGOMAP_SOURCE_DIR;
    Asset motion = Load(root + "/assets/motions/hands_on_belly.glb");
    if (motion.clips.empty()) motion = Load(root + "/assets/characters/performer.glb");
    Asset child = Load(root + "/assets/characters/child.glb");
    auto s = BuildCharacter(motion, {});
    auto t = BuildCharacter(child, {});
    if (!s.ok() || !t.ok()) return f;
    f.source = *s;
    f.target = *t;
    if (!motion.clips.empty()) f.clip = motion.clips[0];
    f.ok = true;
    return f;
  }();
  return fx;
}

void RunRetarget(benchmark::State& state, RetargetMode mode,
                 float importanceCutoff = RetargetOptions().importanceCutoff, bool feet = true) {
  const Fixture& fx = GetFixture();
  if (!fx.ok) {
    state.SkipWithError("assets missing");
    return;
  }
  RetargetOptions options;
  options.mode = mode;
  options.importanceCutoff = importanceCutoff;
  options.footPlanting = feet;
  options.legsFollowSource = feet;
  auto r = Retargeter::Create(fx.source, fx.target, options);
  std::vector<Transform> sourceLocal(fx.source.skeleton.jointCount());
  std::vector<Transform> targetLocal(fx.target.skeleton.jointCount());
  const int frames = fx.clip.tracks.empty() ? 1 : fx.clip.frameCount();
  int f = 0;
  for (auto _ : state) {
    if (fx.clip.tracks.empty())
      sourceLocal = fx.source.restLocal;
    else
      (void)SampleClip(fx.source.skeleton, fx.clip, (f++ % frames) / fx.clip.frameRate, sourceLocal);
    benchmark::DoNotOptimize((*r)->Retarget(sourceLocal, targetLocal).ok());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_RetargetBaseline(benchmark::State& state) { RunRetarget(state, RetargetMode::kBaseline); }
void BM_RetargetEgocentric(benchmark::State& state) { RunRetarget(state, RetargetMode::kEgocentric); }
// docs/choices.md "Importance cutoff": the default leaves entries below 1e-4 of a joint's
// importance sum out; 0 is the paper's blend of every entry.
void BM_RetargetEgocentricExact(benchmark::State& state) {
  RunRetarget(state, RetargetMode::kEgocentric, 0.0f);
}
// docs/choices.md "Floor and foot planting", "Legs away from contact": their cost, off.
void BM_RetargetEgocentricNoFeet(benchmark::State& state) {
  RunRetarget(state, RetargetMode::kEgocentric, RetargetOptions().importanceCutoff, false);
}
BENCHMARK(BM_RetargetBaseline);
BENCHMARK(BM_RetargetEgocentric);
BENCHMARK(BM_RetargetEgocentricExact);
BENCHMARK(BM_RetargetEgocentricNoFeet);

// Stages on the source rest pose.
struct Stages {
  HumanoidPose pose;
  PosedSurface surface;
  EgocentricCoordinates coordinates;
  EgocentricTargets targets;
  EgocentricPlanes planes;
  RelaxedPlanes relaxed;
};

Stages* PrepareStages() {
  static Stages s;
  const Fixture& fx = GetFixture();
  if (!fx.ok) return nullptr;
  s.pose = fx.source.restPose;
  PoseBodySurface(fx.source.surface, s.pose, &s.surface);
  return &s;
}

void BM_EgocentricCoordinates(benchmark::State& state) {
  Stages* s = PrepareStages();
  if (!s) return state.SkipWithError("assets missing");
  ComputeEgocentricCoordinates stage;
  stage.pose = &s->pose;
  stage.surface = &s->surface;
  stage.output = &s->coordinates;
  for (auto _ : state) benchmark::DoNotOptimize(stage.Run().ok());
}
BENCHMARK(BM_EgocentricCoordinates);

void BM_Denormalization(benchmark::State& state) {
  Stages* s = PrepareStages();
  if (!s) return state.SkipWithError("assets missing");
  ComputeEgocentricCoordinates coords;
  coords.pose = &s->pose;
  coords.surface = &s->surface;
  coords.output = &s->coordinates;
  (void)coords.Run();
  DenormalizeEgocentricCoordinates stage;
  stage.pose = &s->pose;
  stage.surface = &s->surface;
  stage.coordinates = &s->coordinates;
  stage.output = &s->targets;
  for (auto _ : state) benchmark::DoNotOptimize(stage.Run().ok());
}
BENCHMARK(BM_Denormalization);

void BM_PlanesAndRelaxation(benchmark::State& state) {
  Stages* s = PrepareStages();
  if (!s) return state.SkipWithError("assets missing");
  ComputeEgocentricPlanes planes;
  planes.surface = &s->surface;
  planes.output = &s->planes;
  RelaxEgocentricPlanes relax;
  relax.surface = &s->surface;
  relax.planes = &s->planes;
  relax.output = &s->relaxed;
  for (auto _ : state) {
    benchmark::DoNotOptimize(planes.Run().ok());
    benchmark::DoNotOptimize(relax.Run().ok());
  }
}
BENCHMARK(BM_PlanesAndRelaxation);

void BM_PoseBodySurface(benchmark::State& state) {
  Stages* s = PrepareStages();
  if (!s) return state.SkipWithError("assets missing");
  const Fixture& fx = GetFixture();
  for (auto _ : state) {
    PoseBodySurface(fx.source.surface, s->pose, &s->surface);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PoseBodySurface);

}  // namespace
}  // namespace egomap
