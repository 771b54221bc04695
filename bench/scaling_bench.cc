// Issue 6 benchmarks: how the egocentric-coordinates cost grows with the number of trunk
// triangles, and clip throughput in frames per second.
//
// The trunk mesh size is the compile-time constant kTrunkTriangleCount, so the library cannot be
// run on 34..1000 triangles. BM_EgocentricElementKernel runs the per-element work of METHOD.md
// sections 3-4 (closest point, Appendix A importances, displacement and orientation in the element
// frame, kinematic-path scale, denormalisation on a target triangle, importance-weighted blend)
// for 8 joints over a synthetic array of N triangles, written with the same public geometry
// functions the library uses. Its time per element and the fitted complexity (Google Benchmark's
// BigO) show the stage is linear in N; BM_ComputeEgocentricCoordinatesShipped gives the real stage
// on the shipped 58-triangle mesh for comparison (docs/RESULTS.md).
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "../tests/egocentric_test_pose.h"
#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "engine/egocentric_coordinates.h"
#include "engine/geometry.h"
#include "egomap/io.h"
#include "egomap/retargeter.h"

namespace egomap {
namespace {

// N triangles on a deterministic bumpy cylinder around the trunk (radius 0.15 m, 0.9..1.5 m up),
// posed twice: a source and a target 0.8 times smaller.
struct SyntheticTrunk {
  std::vector<SurfaceTriangle> source, target;
};

SurfaceTriangle MakeTriangle(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  SurfaceTriangle t;
  t.aWorld = a;
  t.bWorld = b;
  t.cWorld = c;
  const glm::vec3 cross = glm::cross(b - a, c - a);
  t.area = 0.5f * glm::length(cross);
  t.normalWorld = t.area > 0 ? glm::normalize(cross) : glm::vec3(0.0f);
  t.frameWorld = FrameFromAxes(glm::normalize(b - a), t.normalWorld);
  return t;
}

SyntheticTrunk MakeTrunk(int n) {
  SyntheticTrunk trunk;
  for (int i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    const float angle = 2.399963f * f;  // golden angle: spread around the cylinder
    const float y = 0.9f + 0.6f * std::fmod(0.618034f * f, 1.0f);
    auto point = [&](float da, float dy) {
      const float r = 0.15f + 0.01f * std::sin(3.0f * (angle + da));
      return glm::vec3(r * std::sin(angle + da), y + dy, r * std::cos(angle + da));
    };
    const glm::vec3 a = point(0.0f, 0.0f), b = point(0.25f, 0.0f), c = point(0.1f, 0.08f);
    trunk.source.push_back(MakeTriangle(a, b, c));
    trunk.target.push_back(MakeTriangle(0.8f * a, 0.8f * b, 0.8f * c));
  }
  return trunk;
}

// Joint positions and rotations of the shared reaching pose (tests/egocentric_test_pose.h).
struct KernelJoints {
  std::array<glm::vec3, kEgocentricJointCount> positionWorld;
  std::array<glm::quat, kEgocentricJointCount> rotationWorld;
  std::array<float, kEgocentricJointCount> pathScale;  // tau of a 4-segment kinematic path
};

KernelJoints MakeJoints() {
  const HumanoidPose pose = test::MakeReachingPose();
  KernelJoints joints;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const int bone = Index(EgocentricJointBone(j));
    joints.positionWorld[j] = pose.positionWorld[bone];
    joints.rotationWorld[j] = pose.rotationWorld[bone];
    joints.pathScale[j] = 0.6f + 0.05f * j;
  }
  return joints;
}

// One frame: per joint, every triangle's egocentric coordinate on the source and its
// denormalised candidate on the target, blended by normalised importance (METHOD.md 3-4).
glm::vec3 RunKernel(const SyntheticTrunk& trunk, const KernelJoints& joints) {
  constexpr float kEpsilon = 1e-3f;
  glm::vec3 total(0.0f);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const glm::vec3 p = joints.positionWorld[j];
    glm::vec3 blended(0.0f);
    glm::quat orientation(0, 0, 0, 0);
    float importanceSum = 0.0f;
    for (size_t e = 0; e < trunk.source.size(); ++e) {
      const SurfaceTriangle& s = trunk.source[e];
      const TrianglePoint closest = ClosestPointOnTriangle(p, s.aWorld, s.bWorld, s.cWorld);
      const glm::vec3 v = p - closest.point;
      const float length = glm::length(v);
      const float cosAlpha = length > kEpsilon ? glm::dot(s.normalWorld, v) / length : 1.0f;
      const float importance =
          ProximityImportance(length, kEpsilon) * OrthogonalityImportance(cosAlpha, kEpsilon);
      const glm::quat frameInverse = glm::inverse(s.frameWorld);
      const glm::vec3 displacementNormalized = frameInverse * v / joints.pathScale[j];
      const glm::quat beta = frameInverse * joints.rotationWorld[j];
      // Denormalise on the target triangle (target path scale 0.8 tau).
      const SurfaceTriangle& t = trunk.target[e];
      const glm::vec3 referenceTarget = closest.barycentric.x * t.aWorld +
                                        closest.barycentric.y * t.bWorld +
                                        closest.barycentric.z * t.cWorld;
      const glm::vec3 candidate =
          referenceTarget + t.frameWorld * displacementNormalized * (0.8f * joints.pathScale[j]);
      blended += importance * candidate;
      orientation += importance * SameHemisphere(t.frameWorld * beta, joints.rotationWorld[j]);
      importanceSum += importance;
    }
    total += blended / importanceSum + glm::vec3(orientation.x, orientation.y, orientation.z);
  }
  return total;
}

void BM_EgocentricElementKernel(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const SyntheticTrunk trunk = MakeTrunk(n);
  const KernelJoints joints = MakeJoints();
  for (auto _ : state) benchmark::DoNotOptimize(RunKernel(trunk, joints));
  state.SetComplexityN(n);
  // Elements per second: joints x triangles.
  state.SetItemsProcessed(state.iterations() * kEgocentricJointCount * n);
}
BENCHMARK(BM_EgocentricElementKernel)->Arg(34)->Arg(100)->Arg(300)->Arg(1000)->Complexity();

// The library stage on the shipped mesh (kTrunkTriangleCount triangles + 8 capsules per joint).
void BM_ComputeEgocentricCoordinatesShipped(benchmark::State& state) {
  const HumanoidPose pose = test::MakeReachingPose();
  BodySurfaceCalibration calibration;
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const float f = static_cast<float>(v);
    calibration.vertexOffsetCanonical[v] = glm::vec3(
        0.12f * std::sin(1.7f * f), 0.08f * std::cos(2.3f * f), 0.1f * std::sin(0.9f * f + 0.4f));
  }
  for (int s = 0; s < kLimbSegmentCount; ++s)
    calibration.capsuleRadius[s] = test::kTestCapsuleRadius[s];
  PosedSurface surface;
  PoseBodySurface(calibration, pose, &surface);
  auto coordinates = std::make_unique<EgocentricCoordinates>();
  ComputeEgocentricCoordinates stage;
  stage.pose = &pose;
  stage.surface = &surface;
  stage.output = coordinates.get();
  for (auto _ : state) {
    Status st = stage.Run();
    benchmark::DoNotOptimize(st);
  }
  state.SetItemsProcessed(state.iterations() * kEgocentricJointCount * kSurfaceElementCount);
  state.counters["triangles"] = kTrunkTriangleCount;
}
BENCHMARK(BM_ComputeEgocentricCoordinatesShipped);

// Clip throughput: RetargetClip of a shipped contact motion (performer -> child), frames/s.
struct ClipFixture {
  Character source, target;
  AnimationClip clip;
  bool ok = false;
};

const ClipFixture& GetClipFixture() {
  static ClipFixture fx = [] {
    ClipFixture f;
    auto load = [](const std::string& path) {
      std::ifstream in(path, std::ios::binary);
      std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
      auto a = LoadAsset(bytes, {});
      return a.ok() ? *a : Asset();
    };
    const std::string root = EGOMAP_SOURCE_DIR;
    Asset motion = load(root + "/assets/motions/hands_on_belly.glb");
    Asset child = load(root + "/assets/characters/child.glb");
    if (motion.clips.empty()) return f;
    auto s = BuildCharacter(motion, {});
    auto t = BuildCharacter(child, {});
    if (!s.ok() || !t.ok()) return f;
    f.source = *s;
    f.target = *t;
    f.clip = motion.clips[0];
    f.ok = true;
    return f;
  }();
  return fx;
}

void RunClipThroughput(benchmark::State& state, RetargetMode mode) {
  const ClipFixture& fx = GetClipFixture();
  if (!fx.ok) {
    state.SkipWithError("assets/motions/hands_on_belly.glb or child.glb missing");
    return;
  }
  RetargetOptions options;
  options.mode = mode;
  auto r = Retargeter::Create(fx.source, fx.target, options);
  if (!r.ok()) {
    state.SkipWithError(r.message().c_str());
    return;
  }
  const int frames = fx.clip.frameCount();
  for (auto _ : state) {
    auto clip = (*r)->RetargetClip(fx.clip);
    benchmark::DoNotOptimize(clip);
  }
  // items/s = frames per second of CPU time.
  state.SetItemsProcessed(state.iterations() * frames);
  state.counters["frames"] = frames;
}
void BM_ClipThroughputEgocentric(benchmark::State& state) {
  RunClipThroughput(state, RetargetMode::kEgocentric);
}
void BM_ClipThroughputBaseline(benchmark::State& state) {
  RunClipThroughput(state, RetargetMode::kBaseline);
}
BENCHMARK(BM_ClipThroughputEgocentric)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClipThroughputBaseline)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace egomap
