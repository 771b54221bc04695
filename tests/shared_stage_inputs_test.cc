// The per-pose values the Retargeter computes once and hands to several stages must
// give the stages' results bit for bit: ComputeTriangleTests for the coordinates, the
// denormalisation and the trunk clearance, SegmentFramesWorld for SegmentFrameWorld.
#include <gtest/gtest.h>

#include <cstring>

#include "egocentric_test_pose.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "engine/egocentric_planes.h"
#include "engine/geometry.h"
#include "engine/trunk_clearance.h"

namespace egomap {
namespace {

template <typename T>
bool SameBits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// Field by field: EgocentricCoordinate has tail padding, whose bytes are whatever the memory held
// (under WebAssembly they differ between two stack objects).
bool SameBits(const EgocentricCoordinate& a, const EgocentricCoordinate& b) {
  return SameBits(a.importance, b.importance) &&
         SameBits(a.referenceNormalized, b.referenceNormalized) &&
         SameBits(a.displacementNormalized, b.displacementNormalized) &&
         SameBits(a.orientationDeviation, b.orientationDeviation) &&
         SameBits(a.pathCosine, b.pathCosine) && a.pathLength == b.pathLength &&
         a.valid == b.valid && a.element == b.element && a.joint == b.joint;
}

// The reaching pose on the test surface (several of whose triangles are collapsed to a point),
// with one more triangle made degenerate by a repeated vertex.
struct Scene {
  HumanoidPose pose = test::MakeReachingPose();
  PosedSurface surface;
  Scene() {
    surface = test::MakeTestSurface(pose);
    const SurfaceTriangle t = surface.triangles[0];
    surface.triangles[0] = test::MakeSurfaceTriangle(t.aWorld, t.aWorld, t.cWorld);
  }
};

TEST(SharedStageInputs, TriangleTestsAreTheStagesOwnTests) {
  Scene scene;
  const TriangleTests tests = ComputeTriangleTests(scene.surface);
  int degenerate = 0;
  for (int t = 0; t < kTrunkTriangleCount; ++t) {
    const SurfaceTriangle& tri = scene.surface.triangles[t];
    EXPECT_EQ(tests.degenerate[t], IsDegenerateTriangle(tri)) << t;
    EXPECT_EQ(tests.zeroArea[t],
              !tests.degenerate[t] && IsZeroAreaTriangle(tri.aWorld, tri.bWorld, tri.cWorld))
        << t;
    degenerate += tests.degenerate[t];
  }
  EXPECT_TRUE(tests.degenerate[0]);
  EXPECT_GT(degenerate, 1);
  EXPECT_LT(degenerate, kTrunkTriangleCount);  // and usable triangles to project on
}

TEST(SharedStageInputs, GivenTriangleTestsGiveTheSameCoordinatesAndTargets) {
  Scene scene;
  const TriangleTests tests = ComputeTriangleTests(scene.surface);
  EgocentricCoordinates own, shared;
  ComputeEgocentricCoordinates stage;
  stage.pose = &scene.pose;
  stage.surface = &scene.surface;
  stage.output = &own;
  ASSERT_TRUE(stage.Run().ok());
  stage.output = &shared;
  stage.triangleTests = &tests;
  ASSERT_TRUE(stage.Run().ok());
  EXPECT_TRUE(SameBits(own.importanceSum, shared.importanceSum));
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_GT(own.validCount[j], 0);
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      EXPECT_TRUE(SameBits(own.entries[j][e], shared.entries[j][e])) << j << " " << e;
      EXPECT_TRUE(SameBits(own.debug[j][e], shared.debug[j][e])) << j << " " << e;
    }
  }
  // On a target 1.2 times the size.
  const HumanoidPose targetPose =
      test::TransformPose(scene.pose, glm::quat(1, 0, 0, 0), 1.2f, glm::vec3(0.1f, 0, 0));
  PosedSurface targetSurface = test::MakeTestSurface(targetPose, 1.2f);
  targetSurface.triangles[0] = test::MakeSurfaceTriangle(targetSurface.triangles[0].aWorld,
                                                         targetSurface.triangles[0].aWorld,
                                                         targetSurface.triangles[0].cWorld);
  const TriangleTests targetTests = ComputeTriangleTests(targetSurface);
  EgocentricTargets ownTargets, sharedTargets;
  DenormalizeEgocentricCoordinates denorm;
  denorm.pose = &targetPose;
  denorm.surface = &targetSurface;
  denorm.coordinates = &own;
  denorm.output = &ownTargets;
  ASSERT_TRUE(denorm.Run().ok());
  denorm.output = &sharedTargets;
  denorm.triangleTests = &targetTests;
  ASSERT_TRUE(denorm.Run().ok());
  EXPECT_TRUE(SameBits(ownTargets.positionWorld, sharedTargets.positionWorld));
  EXPECT_TRUE(SameBits(ownTargets.rotationWorld, sharedTargets.rotationWorld));
  EXPECT_TRUE(SameBits(ownTargets.normalizedImportance, sharedTargets.normalizedImportance));
  EXPECT_EQ(ownTargets.normalizedImportance[0][0], 0.0f);  // the degenerate triangle is unused
}

TEST(SharedStageInputs, GivenTriangleTestsGiveTheSameTrunkClearance) {
  Scene scene;
  const TriangleTests tests = ComputeTriangleTests(scene.surface);
  TrunkClearances own, shared;
  ComputeTrunkClearance stage;
  stage.sourceSurface = &scene.surface;
  stage.targetSurface = &scene.surface;
  stage.sourceHeight = 1.7f;
  stage.targetHeight = 1.7f;
  stage.output = &own;
  ASSERT_TRUE(stage.Run().ok());
  stage.output = &shared;
  stage.sourceTriangleTests = &tests;
  stage.targetTriangleTests = &tests;
  ASSERT_TRUE(stage.Run().ok());
  for (int arm = 0; arm < 2; ++arm) {
    EXPECT_GE(own.arms[arm].triangle, 0) << arm;
    EXPECT_EQ(own.arms[arm].triangle, shared.arms[arm].triangle) << arm;
    EXPECT_EQ(own.arms[arm].active, shared.arms[arm].active) << arm;
    EXPECT_TRUE(SameBits(own.arms[arm].elbowBound, shared.arms[arm].elbowBound)) << arm;
    EXPECT_TRUE(SameBits(own.arms[arm].normalWorld, shared.arms[arm].normalWorld)) << arm;
    EXPECT_TRUE(SameBits(own.arms[arm].sourceGap, shared.arms[arm].sourceGap)) << arm;
  }
}

TEST(SharedStageInputs, SegmentFramesWorldIsSegmentFrameWorldBitForBit) {
  Scene scene;
  PosedSurface surface = scene.surface;
  // One capsule too short for an axis: SegmentFrameWorld's fallback to its normalised frame.
  SurfaceCapsule& shortCapsule = surface.capsules[3];
  shortCapsule.endWorld = shortCapsule.startWorld;
  shortCapsule.length = 0.0f;
  shortCapsule.frameWorld = glm::quat(2.0f, 0.0f, 0.0f, 0.0f);
  const std::array<glm::quat, kLimbSegmentCount> frames = SegmentFramesWorld(surface);
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const glm::quat one = SegmentFrameWorld(surface.capsules[s]);
    EXPECT_TRUE(SameBits(one, frames[s])) << s;
  }
  EXPECT_EQ(frames[3].w, 1.0f);
}

}  // namespace
}  // namespace egomap
