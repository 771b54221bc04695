// Per-frame cost of the egocentric coordinates (METHOD.md 3) and their denormalisation (4):
// 8 joints x (58 trunk/head triangles + 6 capsules) on the posed body surface.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "../tests/egocentric_test_pose.h"
#include "egomap/body_surface.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"

namespace egomap {
namespace {

// Deterministic offsets so every trunk triangle is a real (non-degenerate) element.
BodySurfaceCalibration BenchCalibration(float scale) {
  BodySurfaceCalibration calibration;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const float f = static_cast<float>(v);
    calibration.vertexOffsetCanonical[v] =
        scale * glm::vec3(0.12f * std::sin(1.7f * f), 0.08f * std::cos(2.3f * f),
                          0.1f * std::sin(0.9f * f + 0.4f));
  }
  for (int s = 0; s < kLimbSegmentCount; ++s)
    calibration.capsuleRadius[s] = scale * test::kTestCapsuleRadius[s];
  return calibration;
}

struct BenchData {
  HumanoidPose sourcePose = test::MakeReachingPose();
  HumanoidPose targetPose =
      test::TransformPose(sourcePose, glm::quat(1, 0, 0, 0), 0.8f, glm::vec3(0.0f));
  PosedSurface sourceSurface, targetSurface;
  EgocentricCoordinates coordinates;
  EgocentricTargets targets;
  BenchData() {
    PoseBodySurface(BenchCalibration(1.0f), sourcePose, &sourceSurface);
    PoseBodySurface(BenchCalibration(0.8f), targetPose, &targetSurface);
  }
};

void BM_ComputeEgocentricCoordinates(benchmark::State& state) {
  auto data = std::make_unique<BenchData>();
  ComputeEgocentricCoordinates stage;
  stage.pose = &data->sourcePose;
  stage.surface = &data->sourceSurface;
  stage.output = &data->coordinates;
  for (auto _ : state) {
    Status s = stage.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data->coordinates.importanceSum.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ComputeEgocentricCoordinates);

void BM_DenormalizeEgocentricCoordinates(benchmark::State& state) {
  auto data = std::make_unique<BenchData>();
  ComputeEgocentricCoordinates compute;
  compute.pose = &data->sourcePose;
  compute.surface = &data->sourceSurface;
  compute.output = &data->coordinates;
  if (!compute.Run().ok()) state.SkipWithError("compute failed");
  DenormalizeEgocentricCoordinates stage;
  stage.pose = &data->targetPose;
  stage.surface = &data->targetSurface;
  stage.coordinates = &data->coordinates;
  stage.output = &data->targets;
  for (auto _ : state) {
    Status s = stage.Run();
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(data->targets.positionWorld.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DenormalizeEgocentricCoordinates);

// Both stages, as the retargeter runs them each frame.
void BM_EgocentricComputeAndDenormalize(benchmark::State& state) {
  auto data = std::make_unique<BenchData>();
  ComputeEgocentricCoordinates compute;
  compute.pose = &data->sourcePose;
  compute.surface = &data->sourceSurface;
  compute.output = &data->coordinates;
  DenormalizeEgocentricCoordinates denormalize;
  denormalize.pose = &data->targetPose;
  denormalize.surface = &data->targetSurface;
  denormalize.coordinates = &data->coordinates;
  denormalize.output = &data->targets;
  for (auto _ : state) {
    if (!compute.Run().ok() || !denormalize.Run().ok()) state.SkipWithError("stage failed");
    benchmark::DoNotOptimize(data->targets.positionWorld.data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EgocentricComputeAndDenormalize);

}  // namespace
}  // namespace egomap
