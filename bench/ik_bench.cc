// Per-frame cost of the egocentric planes (METHOD.md 5: build on the source, relax on the target)
// and of the analytic limb IK under the relaxed half-spaces (METHOD.md 7), for all four limbs.
#include <benchmark/benchmark.h>

#include "engine/egocentric_planes.h"
#include "engine/limb_ik.h"

namespace egomap {
namespace {

SurfaceCapsule Capsule(const glm::vec3& start, const glm::vec3& end, float radius) {
  SurfaceCapsule c;
  c.startWorld = start;
  c.endWorld = end;
  c.radius = radius;
  c.length = glm::length(end - start);
  c.frameWorld = FrameFromAxes(end - start, glm::vec3(0, 0, 1));
  return c;
}

// A standing body with the forearms crossed in front of the chest, scaled by `scale`.
PosedSurface CrossedArmsSurface(float scale, float radiusScale) {
  PosedSurface s{};
  const float r = radiusScale * scale;
  auto p = [scale](float x, float y, float z) { return scale * glm::vec3(x, y, z); };
  s.capsules[Index(LimbSegment::kLeftUpperArm)] =
      Capsule(p(0.18f, 1.4f, 0), p(0.22f, 1.12f, 0.08f), 0.05f * r);
  s.capsules[Index(LimbSegment::kLeftLowerArm)] =
      Capsule(p(0.22f, 1.12f, 0.08f), p(-0.08f, 1.22f, 0.2f), 0.04f * r);
  s.capsules[Index(LimbSegment::kRightUpperArm)] =
      Capsule(p(-0.18f, 1.4f, 0), p(-0.22f, 1.1f, 0.08f), 0.05f * r);
  s.capsules[Index(LimbSegment::kRightLowerArm)] =
      Capsule(p(-0.22f, 1.1f, 0.08f), p(0.08f, 1.18f, 0.16f), 0.04f * r);
  s.capsules[Index(LimbSegment::kLeftUpperLeg)] =
      Capsule(p(0.1f, 0.9f, 0), p(0.12f, 0.5f, 0.02f), 0.07f * r);
  s.capsules[Index(LimbSegment::kLeftLowerLeg)] =
      Capsule(p(0.12f, 0.5f, 0.02f), p(0.12f, 0.08f, 0), 0.05f * r);
  s.capsules[Index(LimbSegment::kRightUpperLeg)] =
      Capsule(p(-0.1f, 0.9f, 0), p(-0.12f, 0.5f, 0.02f), 0.07f * r);
  s.capsules[Index(LimbSegment::kRightLowerLeg)] =
      Capsule(p(-0.12f, 0.5f, 0.02f), p(-0.12f, 0.08f, 0), 0.05f * r);
  return s;
}

struct BenchData {
  PosedSurface source = CrossedArmsSurface(1.0f, 1.0f);
  PosedSurface target = CrossedArmsSurface(0.7f, 1.6f);  // a short, thick character
  EgocentricPlanes planes;
  RelaxedPlanes relaxed;
  LimbIkProblem problems[kLimbCount];
  LimbIkSolution solutions[kLimbCount];
  BenchData() {
    ComputeEgocentricPlanes{&source, &planes}.Run();
    RelaxEgocentricPlanes{&target, &planes, &relaxed}.Run();
    for (int l = 0; l < kLimbCount; ++l) {
      const SurfaceCapsule& upper = target.capsules[2 * l];
      const SurfaceCapsule& lower = target.capsules[2 * l + 1];
      LimbIkProblem& p = problems[l];
      p.rootWorld = upper.startWorld;
      p.midWorld = upper.endWorld;
      p.endWorld = lower.endWorld;
      p.upperRotationWorld = upper.frameWorld;
      p.lowerRotationWorld = lower.frameWorld;
      p.endRotationWorld = lower.frameWorld;
      // Targets a little off the current pose so the swivel and the planes have work to do.
      p.endTargetWorld = lower.endWorld + glm::vec3(0.03f, 0.02f, 0.04f);
      p.midTargetWorld = upper.endWorld + glm::vec3(-0.02f, 0.0f, 0.05f);
      p.gamma = 0.3f;
      p.upperRadius = upper.radius;
      p.lowerRadius = lower.radius;
      PlanesConstrainingSegment(relaxed, static_cast<LimbSegment>(2 * l), p.upperPlanes);
      PlanesConstrainingSegment(relaxed, static_cast<LimbSegment>(2 * l + 1), p.lowerPlanes);
      p.upperPlaneCount = kPlanesPerSegment;
      p.lowerPlaneCount = kPlanesPerSegment;
    }
  }
};

void BM_ComputeEgocentricPlanes(benchmark::State& state) {
  BenchData data;
  const ComputeEgocentricPlanes stage{&data.source, &data.planes};
  for (auto _ : state) {
    const Status s = stage.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data.planes.planes.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ComputeEgocentricPlanes);

void BM_RelaxEgocentricPlanes(benchmark::State& state) {
  BenchData data;
  const RelaxEgocentricPlanes stage{&data.target, &data.planes, &data.relaxed};
  for (auto _ : state) {
    const Status s = stage.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data.relaxed.relaxed.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_RelaxEgocentricPlanes);

// One limb with its 12 half-spaces.
void BM_SolveLimbIk(benchmark::State& state) {
  BenchData data;
  const SolveLimbIk stage{&data.problems[0], &data.solutions[0]};
  for (auto _ : state) {
    const Status s = stage.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data.solutions[0].midWorld);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_SolveLimbIk);

// What a frame costs in this part of the pipeline: relax 48 planes, solve 4 limbs.
void BM_PlanesAndIkPerFrame(benchmark::State& state) {
  BenchData data;
  const RelaxEgocentricPlanes relax{&data.target, &data.planes, &data.relaxed};
  for (auto _ : state) {
    Status s = relax.Run();
    for (int l = 0; l < kLimbCount && s.ok(); ++l)
      s = SolveLimbIk{&data.problems[l], &data.solutions[l]}.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data.solutions[3].endWorld);
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_PlanesAndIkPerFrame);

}  // namespace
}  // namespace egomap
