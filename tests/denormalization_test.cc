// Denormalisation of egocentric coordinates on the target (METHOD.md section 4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "egocentric_test_pose.h"
#include "engine/denormalization.h"
#include "engine/egocentric_coordinates.h"
#include "test_util.h"

namespace egomap {
namespace {

using test::MakeReachingPose;
using test::MakeTestSurface;
using test::MakeTPose;
using test::TestTriangleElement;

constexpr int kLeftElbow = 0;
constexpr int kLeftHand = 1;

struct Character {
  HumanoidPose pose;
  PosedSurface surface;
};

Character MakeCharacter(const HumanoidPose& pose, float surfaceScale = 1.0f) {
  return {pose, MakeTestSurface(pose, surfaceScale)};
}

std::unique_ptr<EgocentricCoordinates> Coordinates(const Character& source,
                                                   float importanceCutoff = 0.0f) {
  auto out = std::make_unique<EgocentricCoordinates>();
  ComputeEgocentricCoordinates stage;
  stage.pose = &source.pose;
  stage.surface = &source.surface;
  stage.importanceCutoff = importanceCutoff;
  stage.output = out.get();
  Status s = stage.Run();
  EXPECT_TRUE(s.ok()) << s.message();
  return out;
}

// With `gap`, the surface-gap inputs (docs/choices.md "Surface gap") are set too.
struct GapInputs {
  std::array<float, kEgocentricJointCount> sourceRadius, targetRadius;
  std::array<float, kHumanBoneCount> sourceBoneLength;
};

std::unique_ptr<EgocentricTargets> Denormalize(const EgocentricCoordinates& coordinates,
                                               const Character& target,
                                               const GapInputs* gap = nullptr) {
  auto out = std::make_unique<EgocentricTargets>();
  DenormalizeEgocentricCoordinates stage;
  stage.pose = &target.pose;
  stage.surface = &target.surface;
  stage.coordinates = &coordinates;
  stage.output = out.get();
  if (gap != nullptr) {
    stage.sourceJointRadius = &gap->sourceRadius;
    stage.targetJointRadius = &gap->targetRadius;
    stage.sourceBoneLength = &gap->sourceBoneLength;
  }
  Status s = stage.Run();
  EXPECT_TRUE(s.ok()) << s.message();
  return out;
}

std::unique_ptr<EgocentricTargets> Retarget(const Character& source, const Character& target) {
  return Denormalize(*Coordinates(source), target);
}

float AngleBetween(const glm::quat& a, const glm::quat& b) {
  return AngleOf(glm::normalize(glm::conjugate(a) * b));
}

void ExpectNearVec(const glm::vec3& actual, const glm::vec3& expected, float tol,
                   const std::string& what) {
  EXPECT_LE(glm::length(actual - expected), tol)
      << what << ": (" << actual.x << ", " << actual.y << ", " << actual.z << ") vs (" << expected.x
      << ", " << expected.y << ", " << expected.z << ")";
}

HumanoidPose PosesToTest(int i) {
  if (i == 0) return MakeTPose();
  HumanoidPose pose = MakeReachingPose();
  if (i == 2) {
    // Hand touching the belly, a foot near the other shin, a twisted foot.
    test::SetPosition(&pose, HumanBone::kLeftHand, {0.02f, 1.1f, 0.12f});
    test::SetPosition(&pose, HumanBone::kRightFoot, {0.05f, 0.3f, 0.15f});
    pose.rotationWorld[Index(HumanBone::kRightFoot)] =
        glm::normalize(glm::angleAxis(1.1f, glm::normalize(glm::vec3(1, 0.2f, -0.4f))) *
                       pose.rotationWorld[Index(HumanBone::kRightFoot)]);
  }
  return pose;
}

// Source = target: every joint comes back (METHOD.md 8, identities).
TEST(Denormalization, IdentityReturnsEachJoint) {
  for (int i = 0; i < 3; ++i) {
    const Character c = MakeCharacter(PosesToTest(i));
    auto coordinates = Coordinates(c);
    auto targets = Denormalize(*coordinates, c);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const HumanBone bone = EgocentricJointBone(j);
      ExpectNearVec(targets->positionWorld[j], c.pose.positionWorld[Index(bone)], 1e-5f,
                    "pose " + std::to_string(i) + " joint " + std::to_string(j));
      EXPECT_LT(AngleBetween(targets->rotationWorld[j], c.pose.rotationWorld[Index(bone)]), 1e-3f)
          << i << " " << j;
      EXPECT_EQ(targets->usedCount[j], coordinates->validCount[j]);
      EXPECT_EQ(targets->maxImportance[j], coordinates->maxImportance[j]);
      double weightSum = 0.0;
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        weightSum += targets->normalizedImportance[j][e];
        EXPECT_NEAR(targets->normalizedImportance[j][e], NormalizedImportance(*coordinates, j, e),
                    1e-6f);
        if (!coordinates->entries[j][e].valid) continue;
        // Each candidate is the joint itself, each x' the source reference point.
        ExpectNearVec(targets->referencePointWorld[j][e],
                      coordinates->debug[j][e].referencePointWorld, 1e-5f, "x'");
        ExpectNearVec(targets->candidatePositionWorld[j][e], c.pose.positionWorld[Index(bone)],
                      1e-5f, "p'_e " + std::to_string(e));
      }
      EXPECT_NEAR(weightSum, 1.0, 1e-5);
    }
  }
}

// A uniformly scaled target (positions x k about the origin, offsets and radii x k): positions
// x k, rotations unchanged.
TEST(Denormalization, UniformlyScaledTargetScalesPositions) {
  const float k = 1.7f;
  for (int i = 0; i < 3; ++i) {
    const Character source = MakeCharacter(PosesToTest(i));
    const Character target =
        MakeCharacter(test::TransformPose(source.pose, glm::quat(1, 0, 0, 0), k, glm::vec3(0)), k);
    auto targets = Retarget(source, target);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const HumanBone bone = EgocentricJointBone(j);
      ExpectNearVec(targets->positionWorld[j], k * source.pose.positionWorld[Index(bone)], 2e-5f,
                    "joint " + std::to_string(j));
      EXPECT_LT(AngleBetween(targets->rotationWorld[j], source.pose.rotationWorld[Index(bone)]),
                1e-3f);
    }
  }
}

// A rigidly moved target gives the moved positions and rotations.
TEST(Denormalization, TranslatedAndRotatedTargetTransformsTargets) {
  const glm::quat r = glm::angleAxis(2.1f, glm::normalize(glm::vec3(0.2f, 1.0f, -0.3f)));
  const glm::vec3 t(3.0f, -0.5f, 7.25f);
  for (int i = 0; i < 3; ++i) {
    const Character source = MakeCharacter(PosesToTest(i));
    const Character target = MakeCharacter(test::TransformPose(source.pose, r, 1.0f, t));
    auto targets = Retarget(source, target);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const HumanBone bone = EgocentricJointBone(j);
      ExpectNearVec(targets->positionWorld[j], r * source.pose.positionWorld[Index(bone)] + t,
                    5e-5f, "joint " + std::to_string(j));
      EXPECT_LT(AngleBetween(targets->rotationWorld[j], r * source.pose.rotationWorld[Index(bone)]),
                1e-3f);
    }
  }
}

// A target of other proportions: longer arms and legs (x 1.3), bigger trunk offsets (x 1.2).
HumanoidPose LongLimbed(const HumanoidPose& pose) {
  HumanoidPose out = pose;
  using H = HumanBone;
  // Each limb bone moves by 0.3 x its segment from the parent, children follow.
  const H chains[4][3] = {{H::kLeftUpperArm, H::kLeftLowerArm, H::kLeftHand},
                          {H::kRightUpperArm, H::kRightLowerArm, H::kRightHand},
                          {H::kLeftUpperLeg, H::kLeftLowerLeg, H::kLeftFoot},
                          {H::kRightUpperLeg, H::kRightLowerLeg, H::kRightFoot}};
  for (const auto& chain : chains) {
    glm::vec3 shift(0.0f);
    for (int i = 1; i < 3; ++i) {
      const glm::vec3 segment =
          pose.positionWorld[Index(chain[i])] - pose.positionWorld[Index(chain[i - 1])];
      shift += 0.3f * segment;
      out.positionWorld[Index(chain[i])] += shift;
    }
  }
  return out;
}

// Mirroring source and target mirrors the targets, entry by entry (left <-> right joints and
// capsules; the test triangles are left-right symmetric).
TEST(Denormalization, MirroredPoseGivesMirroredTargets) {
  for (int i = 0; i < 3; ++i) {
    const HumanoidPose sourcePose = PosesToTest(i);
    const HumanoidPose targetPose = LongLimbed(sourcePose);
    const Character source = MakeCharacter(sourcePose);
    const Character target = MakeCharacter(targetPose, 1.2f);
    const Character sourceMirror = MakeCharacter(test::MirrorPose(sourcePose));
    const Character targetMirror = MakeCharacter(test::MirrorPose(targetPose), 1.2f);
    auto a = Retarget(source, target);
    auto b = Retarget(sourceMirror, targetMirror);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const int m = MirrorEgocentricJoint(j);
      ExpectNearVec(b->positionWorld[m], test::MirrorX(a->positionWorld[j]), 2e-5f,
                    "pose " + std::to_string(i) + " joint " + std::to_string(j));
      EXPECT_LT(AngleBetween(b->rotationWorld[m], test::MirrorX(a->rotationWorld[j])), 1e-3f);
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        const int me = test::MirrorElement(e);
        EXPECT_NEAR(b->normalizedImportance[m][me], a->normalizedImportance[j][e], 1e-5f);
        ExpectNearVec(b->candidatePositionWorld[m][me],
                      test::MirrorX(a->candidatePositionWorld[j][e]), 2e-5f, "candidate");
      }
    }
  }
}

// A hand touching the belly keeps touching it on a longer-limbed, thicker target: the belly
// candidate is on the target triangle (v' = 0) and it dominates the blend.
TEST(Denormalization, ContactCandidateStaysOnTargetElement) {
  const HumanoidPose sourcePose = PosesToTest(2);
  const Character source = MakeCharacter(sourcePose);
  const Character target = MakeCharacter(LongLimbed(sourcePose), 1.2f);
  auto targets = Retarget(source, target);
  const int belly = TestTriangleElement(test::kBelly);
  const SurfaceTriangle& tri = target.surface.triangles[belly];
  // On the source x = (0.02, 1.1, 0.12): barycentrics (55/204, 89/204, 5/17) on the target.
  const glm::vec3 expected =
      (55.0f / 204.0f) * tri.aWorld + (89.0f / 204.0f) * tri.bWorld + (5.0f / 17.0f) * tri.cWorld;
  ExpectNearVec(targets->referencePointWorld[kLeftHand][belly], expected, 1e-5f, "x'");
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], expected, 1e-5f, "p'_e");
  EXPECT_GT(targets->normalizedImportance[kLeftHand][belly], 0.9f);
  // The blend stays within a centimetre of the contact point.
  EXPECT_LT(glm::length(targets->positionWorld[kLeftHand] - expected), 0.01f);
}

// x' on a target capsule twice as thick and 1.5 times as long: t and the angles are kept.
TEST(Denormalization, CapsuleReferencePointOnOtherProportions) {
  PosedSurface surface;
  SurfaceCapsule& cap = surface.capsules[Index(LimbSegment::kRightLowerArm)];
  cap.startWorld = {-0.5f, 1.45f, 0.0f};
  cap.endWorld = {-0.875f, 1.45f, 0.0f};
  cap.radius = 0.08f;
  cap.frameWorld = FrameFromAxes({-1, 0, 0}, {0, 0, 1});  // X = +Y world, Z = +Z world
  cap.length = 0.375f;
  const int e = CapsuleElementId(LimbSegment::kRightLowerArm);
  // t = 0.4, phi = atan2(0.8, 0.6), theta = 0: axis point (-0.65, 1.45, 0), radial (0, 0.8, 0.6).
  ExpectNearVec(DenormalizeReferencePoint(surface, e, {0.4f, std::atan2(0.8f, 0.6f), 0.0f}),
                {-0.65f, 1.45f + 0.064f, 0.048f}, 1e-6f, "body");
  // On the end cap: t = 1, phi = 0, theta = pi/4: end + r (-sqrt(1/2), 0, sqrt(1/2)).
  const float h = std::sqrt(0.5f);
  ExpectNearVec(DenormalizeReferencePoint(surface, e, {1.0f, 0.0f, glm::quarter_pi<float>()}),
                {-0.875f - 0.08f * h, 1.45f, 0.08f * h}, 1e-6f, "cap");
}

// tau' = sum |s'_k| C_k with the target's own segment lengths (METHOD.md 4).
TEST(Denormalization, KinematicPathScaleUsesTargetSegmentLengths) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = coordinates->entries[kLeftHand][belly];
  // Target: forearm twice as long (hand pushed along the forearm), the rest unchanged.
  HumanoidPose targetPose = source.pose;
  const glm::vec3 elbow = test::PositionOf(targetPose, HumanBone::kLeftLowerArm);
  const glm::vec3 hand = test::PositionOf(targetPose, HumanBone::kLeftHand);
  test::SetPosition(&targetPose, HumanBone::kLeftHand, elbow + 2.0f * (hand - elbow));
  const Character target = MakeCharacter(targetPose);
  // Source tau = 0.1 + 0.12 (upper arm and forearm parts along v); target: 0.1 + 2 * 0.12.
  EXPECT_NEAR(KinematicPathScale(target.pose, target.surface, kLeftHand, belly, entry), 0.34f,
              1e-5f);
  auto targets = Denormalize(*coordinates, target);
  // p'_e = x' + (tau' / tau) v = (0.02, 1.1, 0.12) + (0.34 / 0.22) (0, 0, 0.1).
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly],
                {0.02f, 1.1f, 0.12f + 0.1f * 0.34f / 0.22f}, 1e-5f, "p'_e");
}

// The Retargeter's second pass: same coordinates, limbs moved, trunk unchanged. Reusing the
// trunk entries from the first run gives exactly what a full run gives, also with the importance
// cutoff (the entries it leaves out keep the first run's zeros).
TEST(Denormalization, ReuseTrunkEntriesMatchesAFullRun) {
  for (float cutoff : {0.0f, 1e-4f, 1e-3f}) {
    SCOPED_TRACE(cutoff);
    const Character source = MakeCharacter(MakeReachingPose());
    auto coordinates = Coordinates(source, cutoff);
    HumanoidPose movedPose = source.pose;
    const glm::vec3 elbow = test::PositionOf(movedPose, HumanBone::kLeftLowerArm);
    const glm::vec3 hand = test::PositionOf(movedPose, HumanBone::kLeftHand);
    test::SetPosition(&movedPose, HumanBone::kLeftHand, elbow + 1.5f * (hand - elbow));
    const Character moved = MakeCharacter(movedPose);
    for (int t = 0; t < kTrunkTriangleCount; ++t) {
      ASSERT_EQ(moved.surface.triangles[t].aWorld, source.surface.triangles[t].aWorld);
      ASSERT_EQ(moved.surface.triangles[t].normalWorld, source.surface.triangles[t].normalWorld);
    }
    auto full = Denormalize(*coordinates, moved);
    // First run on the source, then the reusing run on the moved pose into the same output.
    auto reused = Denormalize(*coordinates, source);
    DenormalizeEgocentricCoordinates stage;
    stage.pose = &moved.pose;
    stage.surface = &moved.surface;
    stage.coordinates = coordinates.get();
    stage.output = reused.get();
    stage.reuseTrunkEntries = true;
    ASSERT_TRUE(stage.Run().ok());
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      EXPECT_EQ(reused->positionWorld[j], full->positionWorld[j]) << j;
      EXPECT_EQ(reused->rotationWorld[j], full->rotationWorld[j]) << j;
      EXPECT_EQ(reused->usedCount[j], full->usedCount[j]) << j;
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        EXPECT_EQ(reused->candidatePositionWorld[j][e], full->candidatePositionWorld[j][e]) << j;
        EXPECT_EQ(reused->referencePointWorld[j][e], full->referencePointWorld[j][e]) << j;
        EXPECT_EQ(reused->candidateRotationWorld[j][e], full->candidateRotationWorld[j][e]) << j;
        EXPECT_EQ(reused->normalizedImportance[j][e], full->normalizedImportance[j][e]) << j;
      }
    }
    // The moved forearm changes tau' of the left hand's trunk entries: the reuse is not a no-op.
    auto first = Denormalize(*coordinates, source);
    EXPECT_GT(glm::length(first->positionWorld[kLeftHand] - full->positionWorld[kLeftHand]), 1e-3f);
    // With the cutoff some valid entries are left out (14 with 1e-4, 22 with 1e-3 on this pose).
    int leftOut = 0;
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        if (coordinates->entries[j][e].valid && full->normalizedImportance[j][e] == 0.0f) ++leftOut;
      }
    }
    if (cutoff > 0.0f) {
      EXPECT_GT(leftOut, 10);
    }
  }
}

// The Retargeter skips the mid joints' rotations (the IK reads the end joints' only): everything
// else is bit for bit what a full run gives, and the mid joints keep the pose's rotation.
TEST(Denormalization, WithoutMidJointRotationsOnlyTheMidJointRotationsChange) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  HumanoidPose targetPose = source.pose;
  const glm::vec3 elbow = test::PositionOf(targetPose, HumanBone::kLeftLowerArm);
  const glm::vec3 hand = test::PositionOf(targetPose, HumanBone::kLeftHand);
  test::SetPosition(&targetPose, HumanBone::kLeftHand, elbow + 1.5f * (hand - elbow));
  // The left elbow turned on the target: its blended rotation comes from the other elements.
  glm::quat& elbowRotation = targetPose.rotationWorld[Index(HumanBone::kLeftLowerArm)];
  elbowRotation = glm::angleAxis(0.5f, glm::vec3(0, 1, 0)) * elbowRotation;
  const Character target = MakeCharacter(targetPose);
  auto full = Denormalize(*coordinates, target);
  auto partial = std::make_unique<EgocentricTargets>();
  DenormalizeEgocentricCoordinates stage;
  stage.pose = &target.pose;
  stage.surface = &target.surface;
  stage.coordinates = coordinates.get();
  stage.output = partial.get();
  stage.midJointRotations = false;
  ASSERT_TRUE(stage.Run().ok());
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_EQ(partial->positionWorld[j], full->positionWorld[j]) << j;
    EXPECT_EQ(partial->usedCount[j], full->usedCount[j]) << j;
    const glm::quat poseRotation =
        glm::normalize(target.pose.rotationWorld[Index(EgocentricJointBone(j))]);
    if (IsEndJoint(j)) {
      EXPECT_EQ(partial->rotationWorld[j], full->rotationWorld[j]) << j;
    } else {
      EXPECT_EQ(partial->rotationWorld[j], poseRotation) << j;
      // The blended rotation differs from the pose's: skipping it is not a no-op.
      if (j == kLeftElbow) {
        EXPECT_NEAR(AngleOf(full->rotationWorld[j] * glm::conjugate(poseRotation)), 0.5f, 1e-3f);
      }
    }
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      EXPECT_EQ(partial->candidatePositionWorld[j][e], full->candidatePositionWorld[j][e]) << j;
      EXPECT_EQ(partial->normalizedImportance[j][e], full->normalizedImportance[j][e]) << j;
      if (IsEndJoint(j))
        EXPECT_EQ(partial->candidateRotationWorld[j][e], full->candidateRotationWorld[j][e]) << j;
      else
        EXPECT_EQ(partial->candidateRotationWorld[j][e], glm::quat(1, 0, 0, 0)) << j;
    }
  }
}

// Capsule partial segment: |s'_0| = t L' on the target.
TEST(Denormalization, CapsulePartialSegmentScalesWithTargetCapsule) {
  HumanoidPose pose = MakeTPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {-0.6f, 1.45f, 0.2f});
  test::SetPosition(&pose, HumanBone::kLeftLowerArm, {0.0f, 1.45f, 0.3f});
  const Character source = MakeCharacter(pose);
  auto coordinates = Coordinates(source);
  const int e = CapsuleElementId(LimbSegment::kRightLowerArm);
  const EgocentricCoordinate& entry = coordinates->entries[kLeftHand][e];
  ASSERT_TRUE(entry.valid);
  ASSERT_EQ(entry.pathLength, 6);
  // v = (0, 0, 0.16) is orthogonal to the capsule axis: C_0 = 0, so tau' ignores t L'.
  EXPECT_NEAR(entry.pathCosine[0], 0.0f, 1e-6f);
  // Only lUpperArm->lLowerArm (-0.2, 0, 0.3) and lLowerArm->lHand (-0.6, 0, -0.1) are along v.
  float tau = 0.3f + 0.1f;
  EXPECT_NEAR(coordinates->debug[kLeftHand][e].kinematicPathScale, tau, 1e-5f);
  // Target with that forearm capsule three times longer: the joint target is unchanged.
  Character target = source;
  SurfaceCapsule& cap = target.surface.capsules[Index(LimbSegment::kRightLowerArm)];
  cap.endWorld = cap.startWorld + 3.0f * (cap.endWorld - cap.startWorld);
  EXPECT_NEAR(KinematicPathScale(target.pose, target.surface, kLeftHand, e, entry), tau, 1e-5f);
}

TEST(Denormalization, WeightedQuaternionAverage) {
  const glm::vec3 z(0, 0, 1);
  const glm::quat a = glm::angleAxis(0.4f, z), b = glm::angleAxis(-0.4f, z);
  const float equal[] = {1.0f, 1.0f};
  glm::quat q[] = {a, b};
  EXPECT_LT(AngleOf(WeightedQuaternionAverage(q, equal, 2)), 1e-5f);
  // The sign of a quaternion does not matter (hemisphere alignment).
  glm::quat flipped[] = {a, -b};
  EXPECT_LT(AngleOf(WeightedQuaternionAverage(flipped, equal, 2)), 1e-5f);
  // Weights 3:1 of 0 and 0.8 rad about z: on the geodesic, between 0.1 and 0.4 rad.
  glm::quat c[] = {glm::quat(1, 0, 0, 0), glm::angleAxis(0.8f, z)};
  const float w[] = {0.75f, 0.25f};
  const glm::quat avg = WeightedQuaternionAverage(c, w, 2);
  EXPECT_NEAR(glm::length(glm::vec2(avg.x, avg.y)), 0.0f, 1e-6f);
  // Markley's average of two: tan(2 theta) = w2 sin(2 t) / (w1 + w2 cos(2 t)), half-angle t = 0.4.
  const float halfAngle = 0.5f * std::atan2(0.25f * std::sin(0.8f), 0.75f + 0.25f * std::cos(0.8f));
  EXPECT_NEAR(AngleOf(avg), 2.0f * halfAngle, 1e-4f);
  EXPECT_NEAR(glm::length(avg), 1.0f, 1e-6f);
  const float zero[] = {0.0f, 0.0f};
  EXPECT_LT(AngleOf(WeightedQuaternionAverage(c, zero, 2)), 1e-7f);
  const float single[] = {0.0f, 2.0f};
  EXPECT_LT(AngleBetween(WeightedQuaternionAverage(c, single, 2), c[1]), 1e-5f);
}

// A triangle degenerate on the target only is dropped and lambda-hat renormalised.
TEST(Denormalization, DegenerateTargetTriangleIsDropped) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  Character target = source;
  const int face = TestTriangleElement(test::kFace);
  SurfaceTriangle& tri = target.surface.triangles[face];
  tri = test::MakeSurfaceTriangle(tri.aWorld, tri.aWorld, tri.cWorld);
  auto targets = Denormalize(*coordinates, target);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_EQ(targets->usedCount[j], coordinates->validCount[j] - 1);
    EXPECT_EQ(targets->normalizedImportance[j][face], 0.0f);
    double sum = 0.0;
    for (int e = 0; e < kSurfaceElementCount; ++e) sum += targets->normalizedImportance[j][e];
    EXPECT_NEAR(sum, 1.0, 1e-5);
    // The other candidates still give the joint back (same pose and surface otherwise).
    ExpectNearVec(targets->positionWorld[j],
                  source.pose.positionWorld[Index(EgocentricJointBone(j))], 1e-5f,
                  "joint " + std::to_string(j));
  }
}

// Every bone of the path has zero length on the source: no scale to transfer, C_k = 0 and the
// displacement is carried unscaled (v' = v here, the belly being the same on both).
TEST(Denormalization, ZeroLengthPathKeepsDisplacement) {
  HumanoidPose pose = MakeTPose();
  const glm::vec3 spine = test::PositionOf(pose, HumanBone::kSpine);  // (0, 1.1, 0)
  for (HumanBone b : {HumanBone::kChest, HumanBone::kLeftUpperArm, HumanBone::kLeftLowerArm,
                      HumanBone::kLeftHand}) {
    test::SetPosition(&pose, b, spine);
  }
  const Character source = MakeCharacter(pose);
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = coordinates->entries[kLeftHand][belly];
  ASSERT_TRUE(entry.valid);
  for (int k = 0; k < entry.pathLength; ++k) EXPECT_EQ(entry.pathCosine[k], 0.0f);
  EXPECT_TRUE(IsFinite(entry.displacementNormalized));
  const Character target = MakeCharacter(MakeTPose());
  auto targets = Denormalize(*coordinates, target);
  // x' = (0, 1.1, 0.12) on the target belly, v' = v = (0, 0, -0.12).
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], {0.0f, 1.1f, 0.0f}, 1e-5f,
                "p'_e");
}

// No usable entry: the joint keeps its base-retargeted (target pose) position and rotation.
TEST(Denormalization, NoUsableEntryKeepsTargetPose) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  for (auto& e : coordinates->entries[kLeftHand]) e.valid = false;
  const Character target = MakeCharacter(MakeTPose());
  auto targets = Denormalize(*coordinates, target);
  EXPECT_EQ(targets->usedCount[kLeftHand], 0);
  ExpectNearVec(targets->positionWorld[kLeftHand],
                test::PositionOf(target.pose, HumanBone::kLeftHand), 0.0f, "kept");
  EXPECT_LT(AngleBetween(targets->rotationWorld[kLeftHand],
                         target.pose.rotationWorld[Index(HumanBone::kLeftHand)]),
            1e-6f);
}

// The same identities on the real trunk/head mesh posed by PoseBodySurface (its own triangle
// frames), with a made-up but deterministic calibration.
BodySurfaceCalibration MadeUpCalibration(float scale) {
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

TEST(Denormalization, IdentityAndScaleOnPosedBodySurface) {
  const float k = 0.6f;
  for (int i = 0; i < 3; ++i) {
    Character source{PosesToTest(i), {}};
    PoseBodySurface(MadeUpCalibration(1.0f), source.pose, &source.surface);
    Character scaled{test::TransformPose(source.pose, glm::quat(1, 0, 0, 0), k, glm::vec3(0)), {}};
    PoseBodySurface(MadeUpCalibration(k), scaled.pose, &scaled.surface);
    auto coordinates = Coordinates(source);
    auto same = Denormalize(*coordinates, source);
    auto small = Denormalize(*coordinates, scaled);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const HumanBone bone = EgocentricJointBone(j);
      EXPECT_GT(coordinates->validCount[j], 6);
      ExpectNearVec(same->positionWorld[j], source.pose.positionWorld[Index(bone)], 1e-5f,
                    "identity " + std::to_string(j));
      EXPECT_LT(AngleBetween(same->rotationWorld[j], source.pose.rotationWorld[Index(bone)]),
                1e-3f);
      ExpectNearVec(small->positionWorld[j], k * source.pose.positionWorld[Index(bone)], 1e-5f,
                    "scaled " + std::to_string(j));
    }
  }
}

// Mirror symmetry on the real trunk/head mesh: a left-right symmetric calibration (a vertex's
// offset is the mirror of its mirror vertex's), a target of other proportions and thickness;
// entries map through MirroredTrunkTriangle and MirroredSegment.
BodySurfaceCalibration SymmetricCalibration(float scale) {
  BodySurfaceCalibration calibration = MadeUpCalibration(scale);
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    const int m = MirroredTrunkVertex(v);
    if (m == v) calibration.vertexOffsetCanonical[v].x = 0.0f;
    if (m > v)
      calibration.vertexOffsetCanonical[m] = test::MirrorX(calibration.vertexOffsetCanonical[v]);
  }
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    calibration.capsuleRadius[Index(MirroredSegment(static_cast<LimbSegment>(s)))] =
        calibration.capsuleRadius[s];
  }
  return calibration;
}

TEST(Denormalization, MirroredPoseGivesMirroredTargetsOnPosedBodySurface) {
  for (int v = 0; v < kTrunkVertexCount; ++v) {
    ASSERT_EQ(test::MirrorBone(GetTrunkTopology().vertexAnchor[v]),
              GetTrunkTopology().vertexAnchor[MirroredTrunkVertex(v)]);
  }
  for (int i = 0; i < 3; ++i) {
    const HumanoidPose sourcePose = PosesToTest(i);
    const HumanoidPose targetPose = LongLimbed(sourcePose);
    const HumanoidPose poses[4] = {sourcePose, targetPose, test::MirrorPose(sourcePose),
                                   test::MirrorPose(targetPose)};
    Character c[4];
    for (int k = 0; k < 4; ++k) {
      c[k].pose = poses[k];
      PoseBodySurface(SymmetricCalibration(k % 2 == 0 ? 1.0f : 1.25f), poses[k], &c[k].surface);
    }
    auto a = Retarget(c[0], c[1]);
    auto b = Retarget(c[2], c[3]);
    for (int j = 0; j < kEgocentricJointCount; ++j) {
      const int m = MirrorEgocentricJoint(j);
      ExpectNearVec(b->positionWorld[m], test::MirrorX(a->positionWorld[j]), 2e-5f,
                    "pose " + std::to_string(i) + " joint " + std::to_string(j));
      EXPECT_LT(AngleBetween(b->rotationWorld[m], test::MirrorX(a->rotationWorld[j])), 1e-3f);
      for (int e = 0; e < kSurfaceElementCount; ++e) {
        const int me = e < kTrunkTriangleCount
                           ? MirroredTrunkTriangle(e)
                           : CapsuleElementId(MirroredSegment(
                                 static_cast<LimbSegment>(e - kTrunkTriangleCount)));
        EXPECT_NEAR(b->normalizedImportance[m][me], a->normalizedImportance[j][e], 1e-5f);
        ExpectNearVec(b->candidatePositionWorld[m][me],
                      test::MirrorX(a->candidatePositionWorld[j][e]), 2e-5f,
                      "candidate " + std::to_string(e));
      }
    }
  }
}

// ---- Validate: one test per bad field.

struct DenormFixture {
  Character character = MakeCharacter(MakeReachingPose());
  std::unique_ptr<EgocentricCoordinates> coordinates = Coordinates(character);
  std::unique_ptr<EgocentricTargets> out = std::make_unique<EgocentricTargets>();
  DenormalizeEgocentricCoordinates Stage() {
    DenormalizeEgocentricCoordinates s;
    s.pose = &character.pose;
    s.surface = &character.surface;
    s.coordinates = coordinates.get();
    s.output = out.get();
    return s;
  }
};

void ExpectFailure(const DenormalizeEgocentricCoordinates& stage, const std::string& needle) {
  Status v = stage.Validate();
  EXPECT_FALSE(v.ok());
  EXPECT_NE(v.message().find(needle), std::string::npos) << v.message();
}

TEST(DenormalizationValidate, OkWithInputs) {
  DenormFixture f;
  EXPECT_OK(f.Stage().Validate());
}
TEST(DenormalizationValidate, NullPose) {
  DenormFixture f;
  auto s = f.Stage();
  s.pose = nullptr;
  ExpectFailure(s, "pose is null");
}
TEST(DenormalizationValidate, NullSurface) {
  DenormFixture f;
  auto s = f.Stage();
  s.surface = nullptr;
  ExpectFailure(s, "surface is null");
}
TEST(DenormalizationValidate, NullCoordinates) {
  DenormFixture f;
  auto s = f.Stage();
  s.coordinates = nullptr;
  ExpectFailure(s, "coordinates is null");
}
TEST(DenormalizationValidate, NullOutput) {
  DenormFixture f;
  auto s = f.Stage();
  s.output = nullptr;
  ExpectFailure(s, "output is null");
}
TEST(DenormalizationValidate, NonFiniteTargetPose) {
  DenormFixture f;
  f.character.pose.positionWorld[Index(HumanBone::kRightUpperArm)].z = INFINITY;
  ExpectFailure(f.Stage(), "pose.positionWorld[rightUpperArm] is not finite");
}
TEST(DenormalizationValidate, NonFiniteTargetSurface) {
  DenormFixture f;
  f.character.surface.capsules[Index(LimbSegment::kLeftLowerLeg)].endWorld.x = std::nanf("");
  ExpectFailure(f.Stage(), "surface.capsules[leftLowerLeg] has a non-finite axis end");
}
TEST(DenormalizationValidate, NonFiniteEntry) {
  DenormFixture f;
  const int belly = TestTriangleElement(test::kBelly);
  f.coordinates->entries[kLeftHand][belly].displacementNormalized.y = INFINITY;
  ExpectFailure(f.Stage(),
                "coordinates.entries[1][" + std::to_string(belly) + "] has non-finite values");
}
TEST(DenormalizationValidate, BadImportanceSum) {
  DenormFixture f;
  f.coordinates->importanceSum[5] = std::nanf("");
  ExpectFailure(f.Stage(), "coordinates.importanceSum[5]");
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

std::array<float, kLimbSegmentCount> Radii(float upperArm, float lowerArm, float upperLeg,
                                           float lowerLeg) {
  std::array<float, kLimbSegmentCount> r{};
  for (int l = 0; l < kLimbCount; ++l) {
    const bool arm = l < 2;
    r[Index(UpperSegment(static_cast<Limb>(l)))] = arm ? upperArm : upperLeg;
    r[Index(LowerSegment(static_cast<Limb>(l)))] = arm ? lowerArm : lowerLeg;
  }
  return r;
}

// docs/choices.md "Surface gap": a wrist is closed by the forearm capsule, an elbow by the larger
// of the two capsules meeting there.
TEST(SurfaceGap, JointRadiusOfEachJoint) {
  const auto radii = Radii(0.05f, 0.04f, 0.06f, 0.07f);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const bool arm = j < 4, end = IsEndJoint(j);
    const float expected = arm ? (end ? 0.04f : 0.05f) : (end ? 0.07f : 0.07f);
    EXPECT_FLOAT_EQ(EgocentricJointRadius(radii, j), expected) << "joint " << j;
  }
  EXPECT_FLOAT_EQ(EgocentricJointRadius(radii, -1), 0.0f);
  EXPECT_FLOAT_EQ(EgocentricJointRadius(radii, kEgocentricJointCount), 0.0f);
}

std::unique_ptr<EgocentricTargets> DenormalizeWithGap(const EgocentricCoordinates& coordinates,
                                                      const Character& source,
                                                      const Character& target, float sourceRadius,
                                                      float targetRadius) {
  GapInputs gap;
  gap.sourceRadius.fill(sourceRadius);
  gap.targetRadius.fill(targetRadius);
  gap.sourceBoneLength = BoneLengths(source.pose);
  return Denormalize(coordinates, target, &gap);
}

// Same setting as KinematicPathScaleUsesTargetSegmentLengths: |v| = 0.1 off the belly, tau = 0.22,
// tau' = 0.34. With radii r = 0.03, r' = 0.02 the gap 0.07 scales: d' = 0.02 + 0.07 * 0.34 / 0.22.
TEST(SurfaceGap, TheGapScalesWithThePathAndTheRadiusIsTheTargets) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  HumanoidPose targetPose = source.pose;
  const glm::vec3 elbow = test::PositionOf(targetPose, HumanBone::kLeftLowerArm);
  const glm::vec3 hand = test::PositionOf(targetPose, HumanBone::kLeftHand);
  test::SetPosition(&targetPose, HumanBone::kLeftHand, elbow + 2.0f * (hand - elbow));
  const Character target = MakeCharacter(targetPose);
  auto targets = DenormalizeWithGap(*coordinates, source, target, 0.03f, 0.02f);
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly],
                {0.02f, 1.1f, 0.12f + 0.02f + 0.07f * 0.34f / 0.22f}, 1e-5f, "p'_e");
}

// Equal radii and equal paths: the plain formula's answer (the gap mapping changes nothing).
TEST(SurfaceGap, EqualRadiiOnTheSameBodyGiveEveryJointBack) {
  for (int i = 0; i < 3; ++i) {
    const Character c = MakeCharacter(PosesToTest(i));
    auto coordinates = Coordinates(c);
    auto plain = Denormalize(*coordinates, c);
    auto gap = DenormalizeWithGap(*coordinates, c, c, 0.035f, 0.035f);
    for (int j = 0; j < kEgocentricJointCount; ++j)
      ExpectNearVec(gap->positionWorld[j], plain->positionWorld[j], 1e-5f,
                    "pose " + std::to_string(i) + " joint " + std::to_string(j));
  }
}

// A uniformly scaled target with scaled radii gives the scaled joints (d' = s r + s (d - r)).
TEST(SurfaceGap, UniformlyScaledTargetScalesPositions) {
  const float scale = 0.6f;
  const Character source = MakeCharacter(PosesToTest(2));
  HumanoidPose scaled = source.pose;
  for (auto& p : scaled.positionWorld) p *= scale;
  const Character target = MakeCharacter(scaled, scale);
  auto coordinates = Coordinates(source);
  auto targets = DenormalizeWithGap(*coordinates, source, target, 0.04f, scale * 0.04f);
  auto plain = Denormalize(*coordinates, source);
  for (int j = 0; j < kEgocentricJointCount; ++j)
    ExpectNearVec(targets->positionWorld[j], scale * plain->positionWorld[j], 1e-5f,
                  "joint " + std::to_string(j));
}

// A thicker target limb on the same skeleton: the wrist moves out by the radius difference, so
// the limb's surface stays where the source's was (0.1 off the belly: 0.1 - 0.03 + 0.05).
TEST(SurfaceGap, ThickerTargetLimbStaysOnTheSurface) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  auto targets = DenormalizeWithGap(*coordinates, source, source, 0.03f, 0.05f);
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], {0.02f, 1.1f, 0.12f + 0.12f},
                1e-5f, "p'_e");
}

// The source limb's sphere inside the element (|v| = 0.1 < r = 0.18, same body so tau'/tau = 1):
// the radius term r' - r fades with smoothstep(|v| / r), so d' goes to 0 with |v| like the plain
// formula and a vanishing v's direction never matters: d' = 0.1 + (0.01 - 0.18) s(0.1 / 0.18).
TEST(SurfaceGap, SourceLimbInsideTheElementFadesToThePlainFormula) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  auto targets = DenormalizeWithGap(*coordinates, source, source, 0.18f, 0.01f);
  const float x = 0.1f / 0.18f;
  const float d = 0.1f + (0.01f - 0.18f) * x * x * (3.0f - 2.0f * x);
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], {0.02f, 1.1f, 0.12f + d}, 1e-5f,
                "p'_e");
}

// Never through the element: a target radius far below the source's (r = 0.1 at |v| = 0.1, r'=0).
TEST(SurfaceGap, ThinnerTargetLimbNeverCrossesTheElement) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  auto targets = DenormalizeWithGap(*coordinates, source, source, 0.1f, 0.0f);
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], {0.02f, 1.1f, 0.12f}, 1e-5f,
                "p'_e");
}

// JointOnSurface: the joint centre on the element; its candidate stays there whatever the radii.
TEST(SurfaceGap, JointOnSurface) {
  HumanoidPose pose = MakeReachingPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {0.02f, 1.1f, 0.12f});
  const Character source = MakeCharacter(pose);
  auto coordinates = Coordinates(source);
  const int belly = TestTriangleElement(test::kBelly);
  auto targets = DenormalizeWithGap(*coordinates, source, source, 0.04f, 0.07f);
  ExpectNearVec(targets->candidatePositionWorld[kLeftHand][belly], {0.02f, 1.1f, 0.12f}, 1e-5f,
                "p'_e");
}

// docs/choices.md "A hand whose outline crosses the element": a hand whose extent toward the
// belly is R (every support point at R u, u the direction to the element in the hand's frame),
// |v| = 0.1 off the belly on the same body (tau'/tau = 1), wrist spheres r = 0.03, r' = 0.05.
std::unique_ptr<EgocentricTargets> DenormalizeWithExtent(float sourceExtent, float targetExtent) {
  const Character source = MakeCharacter(MakeReachingPose());
  auto coordinates = Coordinates(source);
  const EgocentricCoordinate& c =
      coordinates->entries[kLeftHand][TestTriangleElement(test::kBelly)];
  const glm::vec3 u =
      -glm::normalize(glm::conjugate(c.orientationDeviation) * c.displacementNormalized);
  std::array<EffectorShape, kEffectorCount> sourceShape{}, targetShape{};
  for (int l = 0; l < kEffectorCount; ++l) {
    sourceShape[l].calibrated = targetShape[l].calibrated = true;
    sourceShape[l].pointCanonical.fill(sourceExtent * u);
    targetShape[l].pointCanonical.fill(targetExtent * u);
  }
  GapInputs gap;
  gap.sourceRadius.fill(0.03f);
  gap.targetRadius.fill(0.05f);
  gap.sourceBoneLength = BoneLengths(source.pose);
  auto out = std::make_unique<EgocentricTargets>();
  DenormalizeEgocentricCoordinates stage;
  stage.pose = &source.pose;
  stage.surface = &source.surface;
  stage.coordinates = coordinates.get();
  stage.output = out.get();
  stage.sourceJointRadius = &gap.sourceRadius;
  stage.targetJointRadius = &gap.targetRadius;
  stage.sourceBoneLength = &gap.sourceBoneLength;
  stage.sourceEffector = &sourceShape;
  stage.targetEffector = &targetShape;
  EXPECT_OK(stage.Run());
  return out;
}

float BellyGap(const EgocentricTargets& targets) {
  return targets.candidatePositionWorld[kLeftHand][TestTriangleElement(test::kBelly)].z - 0.12f;
}

// The hand's outline outside the element (|v| = 0.1 >= R = 0.08): the extents' gap maps,
// d' = R' + (|v| - R) = 0.06 + 0.02.
TEST(SurfaceGap, HandOutsideTheElementMapsTheExtentsGap) {
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.08f, 0.06f)), 0.08f, 1e-5f);
}

// The surface gap's d' for one pair of radii on the same body (tau'/tau = 1), |v| = 0.1.
float GapOf(float r, float rTarget) {
  const float x = 0.1f / r;
  return 0.1f + (x < 1.0f ? x * x * (3.0f - 2.0f * x) : 1.0f) * (rTarget - r);
}

// The fingers through the element by the wrist radius or more (|v| - R = 0.1 - 0.18 <= -r): the
// extents' gap is mostly faded out (0.1 + (0.12 - 0.18) s(0.1 / 0.18) = 0.0650), and the wrist
// sphere's gap r' + (|v| - r) = 0.05 + 0.07 is its floor; a larger extents' gap stays
// (R' = 0.30: 0.1 + 0.12 s(0.1 / 0.18) = 0.1700).
TEST(SurfaceGap, HandCrossingTheElementKeepsTheWristSpheresGapAsAFloor) {
  EXPECT_NEAR(GapOf(0.18f, 0.12f), 0.0650f, 1e-4f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.18f, 0.12f)), 0.12f, 1e-5f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.25f, 0.30f)), 0.12f, 1e-5f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.18f, 0.30f)), 0.1700f, 1e-4f);
}

// Between the two (|v| - R = -0.015, half the wrist radius in): the floor's share is
// smoothstep(0.015 / 0.03) = 0.5, d' = g + 0.5 (0.12 - g) with g = GapOf(0.115, 0.095) = 0.0809;
// and no step at the band's ends, R = 0.1 (share 0) and R = 0.13 (share 1), from either side.
TEST(SurfaceGap, HandPartlyCrossingTakesPartOfTheFloor) {
  const float g = GapOf(0.115f, 0.095f);
  EXPECT_NEAR(g, 0.0809f, 1e-4f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.115f, 0.095f)), g + 0.5f * (0.12f - g), 1e-5f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.1f - 1e-4f, 0.08f)), 0.08f, 2e-4f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.1f + 1e-4f, 0.08f)), 0.08f, 2e-4f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.13f - 1e-4f, 0.08f)), 0.12f, 2e-4f);
  EXPECT_NEAR(BellyGap(*DenormalizeWithExtent(0.13f + 1e-4f, 0.08f)), 0.12f, 2e-4f);
}

// Appendix A eq. (1) on the gap: lambda_p = 1 / (|v| - r), 1 / epsilon once the limb touches.
TEST(SurfaceGap, ProximityImportanceTakesTheGap) {
  const Character source = MakeCharacter(MakeReachingPose());
  const int belly = TestTriangleElement(test::kBelly);
  auto plain = Coordinates(source);
  for (float radius : {0.03f, 0.0995f, 0.2f}) {
    std::array<float, kEgocentricJointCount> r;
    r.fill(radius);
    EgocentricCoordinates out;
    ComputeEgocentricCoordinates stage;
    stage.pose = &source.pose;
    stage.surface = &source.surface;
    stage.output = &out;
    stage.jointRadius = &r;
    ASSERT_OK(stage.Run());
    const float gap = 0.1f - radius;
    const float proximity = gap > stage.epsilon ? 1.0f / gap : 1.0f / stage.epsilon;
    // The plain entry is 1/|v| times the same orthogonality.
    const float orthogonality = plain->entries[kLeftHand][belly].importance * 0.1f;
    EXPECT_NEAR(out.entries[kLeftHand][belly].importance, proximity * orthogonality,
                1e-3f * proximity)
        << "radius " << radius;
  }
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// docs/choices.md "Importance cutoff": entries below the cutoff share of a joint's importance sum
// have no v-hat, beta and C and get no weight; the others keep their values bit for bit.
std::unique_ptr<EgocentricCoordinates> CoordinatesWithCutoff(const HumanoidPose& pose,
                                                             const PosedSurface& surface,
                                                             float cutoff) {
  auto out = std::make_unique<EgocentricCoordinates>();
  ComputeEgocentricCoordinates stage;
  stage.pose = &pose;
  stage.surface = &surface;
  stage.importanceCutoff = cutoff;
  stage.output = out.get();
  EXPECT_OK(stage.Run());
  return out;
}

TEST(ImportanceCutoff, NegligibleEntriesAreLeftOutAndTheRestIsUnchanged) {
  HumanoidPose pose = MakeReachingPose();
  PosedSurface surface;
  PoseBodySurface(MadeUpCalibration(1.0f), pose, &surface);
  auto exact = CoordinatesWithCutoff(pose, surface, 0.0f);
  const float cutoff = 1e-3f;
  auto cut = CoordinatesWithCutoff(pose, surface, cutoff);
  EXPECT_EQ(cut->importanceCutoff, cutoff);
  EXPECT_EQ(exact->importanceCutoff, 0.0f);
  int negligible = 0, kept = 0;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_EQ(cut->importanceSum[j], exact->importanceSum[j]);
    EXPECT_EQ(cut->maxImportance[j], exact->maxImportance[j]);
    EXPECT_EQ(cut->validCount[j], exact->validCount[j]);
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& a = exact->entries[j][e];
      const EgocentricCoordinate& b = cut->entries[j][e];
      ASSERT_EQ(a.valid, b.valid);
      if (!a.valid) continue;
      EXPECT_EQ(a.importance, b.importance);
      EXPECT_EQ(a.referenceNormalized, b.referenceNormalized);
      if (b.importance < cutoff * cut->importanceSum[j]) {
        ++negligible;
        EXPECT_EQ(b.displacementNormalized, glm::vec3(0.0f));
        EXPECT_EQ(b.orientationDeviation, glm::quat(1, 0, 0, 0));
        for (float cosine : b.pathCosine) EXPECT_EQ(cosine, 0.0f);
      } else {
        ++kept;
        EXPECT_EQ(a.displacementNormalized, b.displacementNormalized);
        EXPECT_EQ(a.orientationDeviation, b.orientationDeviation);
        EXPECT_EQ(a.pathCosine, b.pathCosine);
      }
    }
  }
  // Triangles facing away from a joint weigh epsilon times the others (Appendix A, eq. 2 floor).
  EXPECT_GT(negligible, kept / 2);
  EXPECT_GT(kept, 8 * 6);

  // The denormalisation gives them no weight, fades those below twice the cutoff and
  // renormalises the rest: lambda-hat_e = lambda_e f / sum(lambda f), f = smoothstep(1, 2, x / c).
  auto targets = Denormalize(*cut, Character{pose, surface});
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    const float c = cutoff * cut->importanceSum[j];
    double sum = 0.0;
    std::array<double, kSurfaceElementCount> faded{};
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& entry = cut->entries[j][e];
      if (!entry.valid || entry.importance < c) continue;
      double w = entry.importance;
      if (w < 2.0 * c) {
        const double t = (w - c) / c;
        w *= t * t * (3.0 - 2.0 * t);
      }
      faded[e] = w;
      sum += w;
    }
    for (int e = 0; e < kSurfaceElementCount; ++e)
      EXPECT_NEAR(targets->normalizedImportance[j][e], faded[e] / sum, 1e-6) << j << " " << e;
  }
}

// What leaving them out costs: the joint targets move by 3e-5 m at most on the real trunk/head
// mesh, for targets of other proportions (the default cutoff, 1e-4).
TEST(ImportanceCutoff, TargetsMoveByLessThanATenthOfAMillimetre) {
  for (int i = 0; i < 3; ++i) {
    const HumanoidPose pose = PosesToTest(i);
    PosedSurface surface;
    PoseBodySurface(MadeUpCalibration(1.0f), pose, &surface);
    Character target{test::TransformPose(pose, glm::quat(1, 0, 0, 0), 0.7f, glm::vec3(0)), {}};
    PoseBodySurface(MadeUpCalibration(0.9f), target.pose, &target.surface);
    auto exact = Denormalize(*CoordinatesWithCutoff(pose, surface, 0.0f), target);
    auto cut = Denormalize(*CoordinatesWithCutoff(pose, surface, 1e-4f), target);
    float worst = 0.0f;
    for (int j = 0; j < kEgocentricJointCount; ++j)
      worst = std::max(worst, glm::length(cut->positionWorld[j] - exact->positionWorld[j]));
    std::printf("pose %d: importance cutoff 1e-4 moves the targets by at most %.2e m\n", i, worst);
    EXPECT_LT(worst, 1e-4f) << i;
  }
}

// Source = target still gives every joint back: every candidate is the joint itself.
TEST(ImportanceCutoff, IdentityHolds) {
  HumanoidPose pose = PosesToTest(2);
  PosedSurface surface;
  PoseBodySurface(MadeUpCalibration(1.0f), pose, &surface);
  auto same = Denormalize(*CoordinatesWithCutoff(pose, surface, 1e-4f), Character{pose, surface});
  for (int j = 0; j < kEgocentricJointCount; ++j)
    ExpectNearVec(same->positionWorld[j], pose.positionWorld[Index(EgocentricJointBone(j))], 1e-5f,
                  "identity " + std::to_string(j));
}

TEST(ImportanceCutoff, OutOfRangeIsRejected) {
  HumanoidPose pose = MakeReachingPose();
  const PosedSurface surface = MakeTestSurface(pose, 1.0f);
  EgocentricCoordinates out;
  ComputeEgocentricCoordinates stage;
  stage.pose = &pose;
  stage.surface = &surface;
  stage.output = &out;
  for (float bad : {-1e-4f, 0.5f, NAN}) {
    stage.importanceCutoff = bad;
    const Status s = stage.Validate();
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("importanceCutoff must be in [0, 0.5)"), std::string::npos);
  }
  DenormFixture f;
  f.coordinates->importanceCutoff = 0.7f;
  ExpectFailure(f.Stage(), "coordinates->importanceCutoff must be in [0, 0.5)");
}

}  // namespace
}  // namespace egomap
