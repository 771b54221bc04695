#include "engine/egocentric_coordinates.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "egocentric_test_pose.h"
#include "test_util.h"

namespace egomap {
namespace {

using test::MakeReachingPose;
using test::MakeTestSurface;
using test::MakeTPose;
using test::TestTriangleElement;

constexpr float kEps = 1e-3f;
constexpr int kLeftHand = 1;

struct Computed {
  HumanoidPose pose;
  PosedSurface surface;
  std::unique_ptr<EgocentricCoordinates> coordinates = std::make_unique<EgocentricCoordinates>();
};

Computed Compute(const HumanoidPose& pose) {
  Computed c;
  c.pose = pose;
  c.surface = MakeTestSurface(pose);
  ComputeEgocentricCoordinates stage;
  stage.pose = &c.pose;
  stage.surface = &c.surface;
  stage.epsilon = kEps;
  stage.output = c.coordinates.get();
  Status s = stage.Run();
  EXPECT_TRUE(s.ok()) << s.message();
  return c;
}

void ExpectVec(const glm::vec3& actual, const glm::vec3& expected, float tol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

TEST(EgocentricJoints, OrderBonesLimbsAndKinds) {
  EXPECT_EQ(EgocentricJointBone(0), HumanBone::kLeftLowerArm);
  EXPECT_EQ(EgocentricJointBone(1), HumanBone::kLeftHand);
  EXPECT_EQ(EgocentricJointBone(2), HumanBone::kRightLowerArm);
  EXPECT_EQ(EgocentricJointBone(3), HumanBone::kRightHand);
  EXPECT_EQ(EgocentricJointBone(4), HumanBone::kLeftLowerLeg);
  EXPECT_EQ(EgocentricJointBone(5), HumanBone::kLeftFoot);
  EXPECT_EQ(EgocentricJointBone(6), HumanBone::kRightLowerLeg);
  EXPECT_EQ(EgocentricJointBone(7), HumanBone::kRightFoot);
  EXPECT_EQ(EgocentricJointBone(8), HumanBone::kCount);
  EXPECT_EQ(EgocentricJointLimb(3), Limb::kRightArm);
  EXPECT_EQ(EgocentricJointLimb(4), Limb::kLeftLeg);
  EXPECT_EQ(EgocentricJointLimb(-1), Limb::kCount);
  EXPECT_FALSE(IsEndJoint(-1));
  EXPECT_FALSE(IsEndJoint(9));
  EXPECT_EQ(MirrorEgocentricJoint(8), -1);
  EXPECT_EQ(MirrorEgocentricJoint(1), 3);
  EXPECT_EQ(MirrorEgocentricJoint(6), 4);
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_EQ(IsEndJoint(j), j % 2 == 1);
    EXPECT_EQ(LimbEndBone(EgocentricJointLimb(j)) == EgocentricJointBone(j), IsEndJoint(j));
    EXPECT_EQ(EgocentricJointBone(MirrorEgocentricJoint(j)),
              test::MirrorBone(EgocentricJointBone(j)));
  }
}

// Appendix A eq. (1), both branches (epsilon included in the first).
TEST(EgocentricImportance, ProximityBothBranches) {
  EXPECT_FLOAT_EQ(ProximityImportance(0.0f, kEps), 1000.0f);
  EXPECT_FLOAT_EQ(ProximityImportance(5e-4f, kEps), 1000.0f);
  EXPECT_FLOAT_EQ(ProximityImportance(kEps, kEps), 1000.0f);
  EXPECT_FLOAT_EQ(ProximityImportance(0.25f, kEps), 4.0f);
  EXPECT_FLOAT_EQ(ProximityImportance(2e-3f, kEps), 500.0f);
}

// The hand's proximity by its extent: sqrt(g^2 + (0.1 r_J)^2), so a gap of 0 gives 1/(0.1 r_J)
// (286 for a 3.5 cm wrist, not the 1/epsilon = 1000 of eq. (1)) and a far gap stays ~g.
TEST(EgocentricImportance, EffectorProximityIsSoftenedByTheWristRadius) {
  EXPECT_FLOAT_EQ(EffectorProximityLength(0.0f, 0.035f), 0.0035f);
  EXPECT_NEAR(ProximityImportance(EffectorProximityLength(0.0f, 0.035f), kEps), 285.714f, 1e-3f);
  EXPECT_FLOAT_EQ(EffectorProximityLength(0.004f, 0.03f), 0.005f);  // 3-4-5: sqrt(4^2 + 3^2) mm
  EXPECT_NEAR(EffectorProximityLength(0.12f, 0.035f), 0.1200510f, 1e-7f);
  EXPECT_FLOAT_EQ(EffectorProximityLength(0.01f, 0.0f), 0.01f);  // no wrist radius: the gap
  // Increasing in the gap: a nearer element never weighs less.
  for (float g = 0.0f; g < 0.05f; g += 0.001f)
    EXPECT_LT(EffectorProximityLength(g, 0.035f), EffectorProximityLength(g + 0.001f, 0.035f));
}

// Appendix A eq. (2) with the floor choice: epsilon (not cos epsilon ~ 1) when cos alpha <= eps.
TEST(EgocentricImportance, OrthogonalityBothBranchesWithFloor) {
  EXPECT_FLOAT_EQ(OrthogonalityImportance(0.6f, kEps), 0.6f);
  EXPECT_FLOAT_EQ(OrthogonalityImportance(1.0f, kEps), 1.0f);
  EXPECT_FLOAT_EQ(OrthogonalityImportance(kEps, kEps), kEps);
  EXPECT_FLOAT_EQ(OrthogonalityImportance(0.0f, kEps), kEps);
  EXPECT_FLOAT_EQ(OrthogonalityImportance(-0.5f, kEps), kEps);  // facing away: the floor
  EXPECT_LT(OrthogonalityImportance(-1.0f, kEps), OrthogonalityImportance(0.01f, kEps));
}

TEST(KinematicPath, HandToSpineAnchoredTriangle) {
  KinematicPath path = BuildKinematicPath(HumanBone::kSpine, HumanBone::kLeftHand, false);
  ASSERT_EQ(path.length, 4);
  ASSERT_EQ(path.boneCount, 5);
  EXPECT_FALSE(path.startsOnCapsuleAxis);
  EXPECT_EQ(path.bones[0], HumanBone::kSpine);
  EXPECT_EQ(path.bones[1], HumanBone::kChest);
  EXPECT_EQ(path.bones[2], HumanBone::kLeftUpperArm);
  EXPECT_EQ(path.bones[3], HumanBone::kLeftLowerArm);
  EXPECT_EQ(path.bones[4], HumanBone::kLeftHand);
  // Each bone segment is the segment of its child bone from the RequiredParent.
  EXPECT_EQ(path.segmentChild[0], HumanBone::kChest);
  EXPECT_EQ(path.segmentChild[1], HumanBone::kLeftUpperArm);
  EXPECT_EQ(path.segmentChild[2], HumanBone::kLeftLowerArm);
  EXPECT_EQ(path.segmentChild[3], HumanBone::kLeftHand);
}

TEST(KinematicPath, OptionalAnchorStartsFromRequiredAncestor) {
  KinematicPath path = BuildKinematicPath(HumanBone::kUpperChest, HumanBone::kRightLowerArm, false);
  ASSERT_EQ(path.length, 2);
  EXPECT_EQ(path.bones[0], HumanBone::kChest);
  EXPECT_EQ(path.bones[1], HumanBone::kRightUpperArm);
  EXPECT_EQ(path.bones[2], HumanBone::kRightLowerArm);
}

// The longest path: a foot to the opposite forearm capsule, 1 partial + 7 bone segments.
TEST(KinematicPath, LongestPathIsFootToOppositeForearmAndMatchesConstant) {
  const KinematicPath& path = GetKinematicPath(7, CapsuleElementId(LimbSegment::kLeftLowerArm));
  ASSERT_EQ(path.length, 8);
  EXPECT_TRUE(path.startsOnCapsuleAxis);
  const HumanBone expected[] = {HumanBone::kLeftLowerArm,  HumanBone::kLeftUpperArm,
                                HumanBone::kChest,         HumanBone::kSpine,
                                HumanBone::kHips,          HumanBone::kRightUpperLeg,
                                HumanBone::kRightLowerLeg, HumanBone::kRightFoot};
  ASSERT_EQ(path.boneCount, 8);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(path.bones[i], expected[i]) << i;
  int longest = 0;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const KinematicPath& p = GetKinematicPath(j, e);
      EXPECT_EQ(p.length > 0, IsElementOfJoint(j, e)) << j << " " << e;
      if (p.length > 0) {
        EXPECT_EQ(p.bones[p.boneCount - 1], EgocentricJointBone(j));
        EXPECT_EQ(p.length, p.boneCount - 1 + (p.startsOnCapsuleAxis ? 1 : 0));
        EXPECT_EQ(p.startsOnCapsuleAxis, e >= kTrunkTriangleCount);
      }
      for (int i = 0; i + 1 < p.boneCount; ++i) {
        const HumanBone child = p.segmentChild[i];
        const HumanBone other = child == p.bones[i] ? p.bones[i + 1] : p.bones[i];
        EXPECT_TRUE(child == p.bones[i] || child == p.bones[i + 1]);
        EXPECT_EQ(RequiredParent(child), other) << j << " " << e << " " << i;
      }
      longest = std::max(longest, p.length);
    }
  }
  EXPECT_EQ(longest, kMaxKinematicPath);
}

TEST(KinematicPath, OwnLimbCapsulesAreNotElements) {
  EXPECT_FALSE(IsElementOfJoint(1, CapsuleElementId(LimbSegment::kLeftUpperArm)));
  EXPECT_FALSE(IsElementOfJoint(1, CapsuleElementId(LimbSegment::kLeftLowerArm)));
  EXPECT_TRUE(IsElementOfJoint(1, CapsuleElementId(LimbSegment::kRightLowerArm)));
  EXPECT_FALSE(IsElementOfJoint(6, CapsuleElementId(LimbSegment::kRightUpperLeg)));
  EXPECT_TRUE(IsElementOfJoint(6, 0));
  EXPECT_EQ(GetKinematicPath(1, CapsuleElementId(LimbSegment::kLeftLowerArm)).length, 0);
  int count = 0;
  for (int e = 0; e < kSurfaceElementCount; ++e) count += IsElementOfJoint(3, e) ? 1 : 0;
  EXPECT_EQ(count, kTrunkTriangleCount + 6);
}

// Left hand 10 cm in front of the belly triangle a(-0.12,1.05,0.12) b(0.12,1.05,0.12)
// c(0,1.22,0.12), at (0.02, 1.1, 0.22); elbow at (0.25, 1.2, 0.1).
TEST(EgocentricCoordinates, JointTenCentimetresInFrontOfTriangle) {
  Computed c = Compute(MakeReachingPose());
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][belly];
  const EgocentricCoordinateDebug& debug = c.coordinates->debug[kLeftHand][belly];
  ASSERT_TRUE(entry.valid);
  EXPECT_EQ(entry.element, belly);
  EXPECT_EQ(entry.joint, kLeftHand);
  ExpectVec(debug.referencePointWorld, {0.02f, 1.1f, 0.12f}, 1e-6f);
  ExpectVec(debug.displacementWorld, {0.0f, 0.0f, 0.1f}, 1e-6f);
  EXPECT_NEAR(debug.cosAlpha, 1.0f, 1e-6f);     // alpha = 0
  EXPECT_NEAR(entry.importance, 10.0f, 1e-4f);  // (1 / 0.1) * cos 0
  // Barycentrics: w = 0.05 / 0.17, v - u = 0.02 / 0.12, u + v = 1 - w.
  ExpectVec(entry.referenceNormalized, {55.0f / 204.0f, 89.0f / 204.0f, 5.0f / 17.0f}, 1e-6f);
  // R_e: +Y along the median from a to mid(b, c) = (0.06, 1.135, 0.12), i.e. (0.18, 0.085, 0),
  // +Z the normal (0, 0, 1), +X = Y x Z.
  const glm::vec3 median = glm::normalize(glm::vec3(0.18f, 0.085f, 0.0f));
  const glm::quat frame =
      glm::quat_cast(glm::mat3(glm::cross(median, glm::vec3(0, 0, 1)), median, glm::vec3(0, 0, 1)));
  const glm::quat frameWorld = ElementFrameWorld(c.surface, belly);
  EXPECT_NEAR(std::fabs(glm::dot(frameWorld, frame)), 1.0f, 1e-6f);
  // beta = q_e^-1 q_J.
  const glm::quat hand = c.pose.rotationWorld[Index(HumanBone::kLeftHand)];
  EXPECT_NEAR(std::fabs(glm::dot(entry.orientationDeviation, glm::conjugate(frame) * hand)), 1.0f,
              1e-6f);
}

// Kinematic path of the same entry: spine -> chest -> leftUpperArm -> leftLowerArm -> leftHand.
// s1 = (0,0.2,0), s2 = (0.2,0.15,0) are orthogonal to v = (0,0,0.1): C = 0.
// s3 = (0.05,-0.25,0.1): C = 0.1/sqrt(0.075); s4 = (-0.23,-0.1,0.12): C = 0.12/sqrt(0.0773).
// tau = sum |s_k| C_k = 0.1 + 0.12 = 0.22; v-hat = (0, 0, 0.1 / 0.22).
TEST(EgocentricCoordinates, KinematicPathCosinesHandVsBelly) {
  Computed c = Compute(MakeReachingPose());
  const int belly = TestTriangleElement(test::kBelly);
  ASSERT_EQ(GetTrunkTopology().triangleAnchor[belly], HumanBone::kSpine)
      << "the trunk topology needs a spine-anchored triangle for this test";
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][belly];
  ASSERT_EQ(entry.pathLength, 4);
  EXPECT_NEAR(entry.pathCosine[0], 0.0f, 1e-6f);
  EXPECT_NEAR(entry.pathCosine[1], 0.0f, 1e-6f);
  EXPECT_NEAR(entry.pathCosine[2], 0.1f / std::sqrt(0.075f), 1e-5f);
  EXPECT_NEAR(entry.pathCosine[3], 0.12f / std::sqrt(0.0773f), 1e-5f);
  EXPECT_NEAR(c.coordinates->debug[kLeftHand][belly].kinematicPathScale, 0.22f, 1e-5f);
  ExpectVec(entry.displacementNormalized, {0.0f, 0.0f, 0.1f / 0.22f}, 1e-5f);
}

// Right forearm capsule in the T-pose: (-0.5,1.45,0) -> (-0.75,1.45,0), r = 0.04, frame X = +Y
// world, Y = -X world, Z = +Z. Left hand at (-0.6, 1.53, 0.06).
TEST(EgocentricCoordinates, CapsuleProjectionOnTheBody) {
  HumanoidPose pose = MakeTPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {-0.6f, 1.53f, 0.06f});
  Computed c = Compute(pose);
  const int e = CapsuleElementId(LimbSegment::kRightLowerArm);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][e];
  const EgocentricCoordinateDebug& debug = c.coordinates->debug[kLeftHand][e];
  ASSERT_TRUE(entry.valid);
  // t = 0.4, axis point (-0.6,1.45,0), radial (0,0.8,0.6): x = (-0.6, 1.482, 0.024).
  ExpectVec(debug.referencePointWorld, {-0.6f, 1.482f, 0.024f}, 1e-6f);
  ExpectVec(debug.displacementWorld, {0.0f, 0.048f, 0.036f}, 1e-6f);
  EXPECT_NEAR(debug.cosAlpha, 1.0f, 1e-6f);
  EXPECT_NEAR(entry.importance, 1.0f / 0.06f, 1e-3f);
  // x-hat = (t, phi = atan2(0.8, 0.6), theta = 0).
  ExpectVec(entry.referenceNormalized, {0.4f, std::atan2(0.8f, 0.6f), 0.0f}, 1e-5f);
  // Path: partial (0.1,0,0), (0.3,0,0), (0.2,-0.15,0), (0.2,0.15,0), (0.3,0,0), (-1.1,0.08,0.06).
  ASSERT_EQ(entry.pathLength, 6);
  const float expected[] = {0.0f, 0.0f, 0.48f, 0.48f, 0.0f, 0.006f / (0.06f * std::sqrt(1.22f))};
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(entry.pathCosine[k], expected[k], 1e-5f) << k;
  // tau = 0.25 * 0.48 * 2 + 0.006 / 0.06 = 0.34; v-hat = R^-1 v / tau = (0.048, 0, 0.036) / 0.34.
  EXPECT_NEAR(debug.kinematicPathScale, 0.34f, 1e-5f);
  ExpectVec(entry.displacementNormalized, {0.048f / 0.34f, 0.0f, 0.036f / 0.34f}, 1e-5f);
}

// Beyond the capsule end: the closest axis point clamps to the end, x lies on the cap.
TEST(EgocentricCoordinates, CapsuleProjectionOnTheCap) {
  HumanoidPose pose = MakeTPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {-0.85f, 1.45f, 0.1f});
  Computed c = Compute(pose);
  const int e = CapsuleElementId(LimbSegment::kRightLowerArm);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][e];
  const float h = std::sqrt(0.5f);
  ExpectVec(c.coordinates->debug[kLeftHand][e].referencePointWorld,
            {-0.75f - 0.04f * h, 1.45f, 0.04f * h}, 1e-6f);
  ExpectVec(entry.referenceNormalized, {1.0f, 0.0f, glm::quarter_pi<float>()}, 1e-5f);
  EXPECT_NEAR(entry.importance, 1.0f / (std::sqrt(0.02f) - 0.04f), 1e-3f);
}

TEST(EgocentricCoordinates, NormalizedImportanceSumsToOne) {
  Computed c = Compute(MakeReachingPose());
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    double sum = 0.0, raw = 0.0;
    float maxRaw = 0.0f;
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      sum += NormalizedImportance(*c.coordinates, j, e);
      const EgocentricCoordinate& entry = c.coordinates->entries[j][e];
      if (entry.valid) {
        raw += entry.importance;
        maxRaw = std::max(maxRaw, entry.importance);
      } else {
        EXPECT_EQ(NormalizedImportance(*c.coordinates, j, e), 0.0f);
      }
    }
    EXPECT_NEAR(sum, 1.0, 1e-5) << j;
    EXPECT_NEAR(c.coordinates->importanceSum[j], raw, 1e-3 * raw) << j;
    EXPECT_EQ(c.coordinates->maxImportance[j], maxRaw) << j;
    // 4 test triangles + the 6 capsules of the other limbs.
    EXPECT_EQ(c.coordinates->validCount[j], test::kTestTriangleCount + 6) << j;
  }
  // The hand 10 cm in front of the belly: lambda-hat = 10 / sum.
  const int belly = TestTriangleElement(test::kBelly);
  EXPECT_NEAR(NormalizedImportance(*c.coordinates, kLeftHand, belly),
              10.0f / c.coordinates->importanceSum[kLeftHand], 1e-6f);
}

// Appendix D: 13 + n scalars per entry.
TEST(EgocentricStorage, ThirteenPlusPathLengthScalars) {
  Computed c = Compute(MakeReachingPose());
  const int belly = TestTriangleElement(test::kBelly);
  EXPECT_EQ(StorageScalarCount(c.coordinates->entries[kLeftHand][belly]), 13 + 4);
  // Left hand vs the 6 other-limb capsules: n = 5, 6, 7, 8, 7, 8 -> 6 * 13 + 41 = 119.
  int capsules = 0;
  for (int s = 0; s < kLimbSegmentCount; ++s)
    capsules += StorageScalarCount(
        c.coordinates->entries[kLeftHand][CapsuleElementId(static_cast<LimbSegment>(s))]);
  EXPECT_EQ(capsules, 119);
  EXPECT_EQ(StorageScalarCount(
                c.coordinates->entries[kLeftHand][CapsuleElementId(LimbSegment::kLeftLowerArm)]),
            0);
  int total = 0;
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& entry = c.coordinates->entries[j][e];
      if (!entry.valid) continue;
      EXPECT_EQ(entry.pathLength, GetKinematicPath(j, e).length);
      total += 13 + GetKinematicPath(j, e).length;
    }
  }
  EXPECT_EQ(StorageScalarCount(*c.coordinates), total);
  // The stored entry holds the 13 + n scalars plus the path length and validity in one word: no
  // debug data inside it.
  EXPECT_LE(sizeof(EgocentricCoordinate), sizeof(float) * (13 + kMaxKinematicPath + 1));
}

// The joint exactly on the surface: |v| = 0, alpha undefined: lambda_perp = 1, C_k = 1, v-hat = 0.
TEST(EgocentricDegenerate, JointOnSurface) {
  HumanoidPose pose = MakeReachingPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {0.02f, 1.1f, 0.12f});
  Computed c = Compute(pose);
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][belly];
  ASSERT_TRUE(entry.valid);
  EXPECT_FLOAT_EQ(entry.importance, 1000.0f);  // (1 / eps) * 1
  ExpectVec(entry.displacementNormalized, glm::vec3(0.0f), 1e-6f);
  for (int k = 0; k < entry.pathLength; ++k) EXPECT_EQ(entry.pathCosine[k], 1.0f);
  // tau = sum |s_k| = 0.2 + 0.25 + sqrt(0.075) + sqrt(0.0633).
  EXPECT_NEAR(c.coordinates->debug[kLeftHand][belly].kinematicPathScale,
              0.45f + std::sqrt(0.075f) + std::sqrt(0.0633f), 1e-5f);
  EXPECT_FLOAT_EQ(c.coordinates->maxImportance[kLeftHand], 1000.0f);
}

TEST(EgocentricDegenerate, ZeroAreaTriangleIsSkipped) {
  HumanoidPose pose = MakeReachingPose();
  PosedSurface surface = MakeTestSurface(pose);
  // A free triangle id made collinear (non-zero edges, zero area).
  int freeId = -1;
  for (int e = 0; e < kTrunkTriangleCount && freeId < 0; ++e) {
    bool used = false;
    for (int i = 0; i < test::kTestTriangleCount; ++i) used = used || TestTriangleElement(i) == e;
    if (!used) freeId = e;
  }
  ASSERT_GE(freeId, 0);
  surface.triangles[freeId] =
      test::MakeSurfaceTriangle({0, 1, 0.2f}, {0.1f, 1, 0.2f}, {0.2f, 1, 0.2f});
  EXPECT_TRUE(IsDegenerateTriangle(surface.triangles[freeId]));
  EXPECT_FALSE(IsDegenerateTriangle(surface.triangles[TestTriangleElement(test::kBelly)]));
  auto out = std::make_unique<EgocentricCoordinates>();
  ComputeEgocentricCoordinates stage;
  stage.pose = &pose;
  stage.surface = &surface;
  stage.output = out.get();
  ASSERT_OK(stage.Run());
  for (int j = 0; j < kEgocentricJointCount; ++j) {
    EXPECT_FALSE(out->entries[j][freeId].valid);
    EXPECT_EQ(StorageScalarCount(out->entries[j][freeId]), 0);
    EXPECT_EQ(out->validCount[j], test::kTestTriangleCount + 6);
  }
}

// A zero-length upper arm on the path: its C_k is 0 and everything stays finite.
TEST(EgocentricDegenerate, ZeroLengthBoneInPath) {
  HumanoidPose pose = MakeReachingPose();
  test::SetPosition(&pose, HumanBone::kLeftLowerArm,
                    test::PositionOf(pose, HumanBone::kLeftUpperArm));
  Computed c = Compute(pose);
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][belly];
  ASSERT_TRUE(entry.valid);
  EXPECT_EQ(entry.pathCosine[2], 0.0f);
  // s4 = hand - upperArm = (-0.18, -0.35, 0.22): C = 0.22 / |s4|, tau = 0.22 * |v| / |v| = 0.22.
  EXPECT_NEAR(entry.pathCosine[3], 0.22f / std::sqrt(0.2033f), 1e-5f);
  EXPECT_NEAR(c.coordinates->debug[kLeftHand][belly].kinematicPathScale, 0.22f, 1e-5f);
  for (int j = 0; j < kEgocentricJointCount; ++j)
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      const EgocentricCoordinate& x = c.coordinates->entries[j][e];
      EXPECT_TRUE(IsFinite(x.displacementNormalized) && IsFinite(x.referenceNormalized) &&
                  IsFinite(x.orientationDeviation) && std::isfinite(x.importance));
    }
}

// v orthogonal to every path segment: tau would be 0; the C_k fall back to 1 (tau = path length).
// Every bone of the path in the z = 0 plane, the hand behind the belly plane z = 0.12.
TEST(EgocentricDegenerate, OrthogonalPathFallsBackToPathLength) {
  HumanoidPose pose = MakeTPose();
  test::SetPosition(&pose, HumanBone::kLeftLowerArm, {0.3f, 1.2f, 0.0f});
  test::SetPosition(&pose, HumanBone::kLeftHand, {0.02f, 1.1f, 0.0f});
  Computed c = Compute(pose);
  const int belly = TestTriangleElement(test::kBelly);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][belly];
  ASSERT_TRUE(entry.valid);
  ExpectVec(c.coordinates->debug[kLeftHand][belly].displacementWorld, {0, 0, -0.12f}, 1e-6f);
  EXPECT_NEAR(entry.importance, (1.0f / 0.12f) * kEps, 1e-5f);  // inside: cos alpha = -1
  ASSERT_EQ(entry.pathLength, 4);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(entry.pathCosine[k], 1.0f) << k;
  // tau = 0.2 + 0.25 + sqrt(0.0725) + sqrt(0.0884).
  const float tau = 0.45f + std::sqrt(0.0725f) + std::sqrt(0.0884f);
  EXPECT_NEAR(c.coordinates->debug[kLeftHand][belly].kinematicPathScale, tau, 1e-5f);
  ExpectVec(entry.displacementNormalized, {0, 0, -0.12f / tau}, 1e-5f);
}

// The joint on a capsule axis: the radial direction falls back to the capsule frame's +Z.
TEST(EgocentricDegenerate, CoincidentCapsuleAxis) {
  HumanoidPose pose = MakeTPose();
  test::SetPosition(&pose, HumanBone::kLeftHand, {-0.6f, 1.45f, 0.0f});
  Computed c = Compute(pose);
  const int e = CapsuleElementId(LimbSegment::kRightLowerArm);
  const EgocentricCoordinate& entry = c.coordinates->entries[kLeftHand][e];
  ASSERT_TRUE(entry.valid);
  ExpectVec(c.coordinates->debug[kLeftHand][e].referencePointWorld, {-0.6f, 1.45f, 0.04f}, 1e-6f);
  ExpectVec(entry.referenceNormalized, {0.4f, 0.0f, 0.0f}, 1e-6f);
  EXPECT_NEAR(c.coordinates->debug[kLeftHand][e].cosAlpha, -1.0f, 1e-6f);  // v points inward
  EXPECT_NEAR(entry.importance, (1.0f / 0.04f) * kEps, 1e-6f);             // lambda_perp floor
}

// ---- Validate: one test per bad field.

struct StageFixture {
  HumanoidPose pose = MakeReachingPose();
  PosedSurface surface = MakeTestSurface(pose);
  std::unique_ptr<EgocentricCoordinates> out = std::make_unique<EgocentricCoordinates>();
  ComputeEgocentricCoordinates Stage() {
    ComputeEgocentricCoordinates s;
    s.pose = &pose;
    s.surface = &surface;
    s.output = out.get();
    return s;
  }
};

void ExpectFailure(const ComputeEgocentricCoordinates& stage, const std::string& needle) {
  Status v = stage.Validate();
  EXPECT_FALSE(v.ok());
  EXPECT_NE(v.message().find(needle), std::string::npos) << v.message();
}

TEST(EgocentricValidate, DefaultsAreOkWithInputs) {
  StageFixture f;
  EXPECT_OK(f.Stage().Validate());
}
TEST(EgocentricValidate, NullPose) {
  StageFixture f;
  auto s = f.Stage();
  s.pose = nullptr;
  ExpectFailure(s, "pose is null");
}
TEST(EgocentricValidate, NullSurface) {
  StageFixture f;
  auto s = f.Stage();
  s.surface = nullptr;
  ExpectFailure(s, "surface is null");
}
TEST(EgocentricValidate, NullOutput) {
  StageFixture f;
  auto s = f.Stage();
  s.output = nullptr;
  ExpectFailure(s, "output is null");
}
TEST(EgocentricValidate, EpsilonZeroNegativeOrNotFinite) {
  for (float bad : {0.0f, -1e-3f, std::nanf(""), INFINITY}) {
    StageFixture f;
    auto s = f.Stage();
    s.epsilon = bad;
    ExpectFailure(s, "epsilon must be finite and > 0");
  }
}
TEST(EgocentricValidate, NonFinitePosePosition) {
  StageFixture f;
  f.pose.positionWorld[Index(HumanBone::kLeftFoot)].y = std::nanf("");
  ExpectFailure(f.Stage(), "pose.positionWorld[leftFoot] is not finite");
}
TEST(EgocentricValidate, ZeroOrNonFinitePoseRotation) {
  StageFixture f;
  f.pose.rotationWorld[Index(HumanBone::kHead)] = glm::quat(0, 0, 0, 0);
  ExpectFailure(f.Stage(), "pose.rotationWorld[head]");
  StageFixture g;
  g.pose.rotationWorld[Index(HumanBone::kChest)].x = INFINITY;
  ExpectFailure(g.Stage(), "pose.rotationWorld[chest]");
}
TEST(EgocentricValidate, NonFiniteSurfaceTriangle) {
  StageFixture f;
  f.surface.triangles[3].bWorld.z = std::nanf("");
  ExpectFailure(f.Stage(), "surface.triangles[3] has a non-finite vertex");
}
TEST(EgocentricValidate, NegativeCapsuleRadius) {
  StageFixture f;
  f.surface.capsules[Index(LimbSegment::kRightUpperLeg)].radius = -0.01f;
  ExpectFailure(f.Stage(), "surface.capsules[rightUpperLeg].radius");
}
TEST(EgocentricValidate, ListsEveryFailure) {
  StageFixture f;
  auto s = f.Stage();
  s.output = nullptr;
  s.epsilon = 0.0f;
  f.pose.positionWorld[Index(HumanBone::kHips)].x = NAN;
  const std::string m = s.Validate().message();
  EXPECT_NE(m.find("output is null"), std::string::npos) << m;
  EXPECT_NE(m.find("epsilon"), std::string::npos) << m;
  EXPECT_NE(m.find("positionWorld[hips]"), std::string::npos) << m;
}

}  // namespace
}  // namespace egomap
