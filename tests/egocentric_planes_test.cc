// Egocentric planes (METHOD.md section 5) and their relaxation (Appendix B), hand-computed.
#include "engine/egocentric_planes.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.h"

namespace egomap {
namespace {

constexpr LimbSegment kI = LimbSegment::kLeftLowerArm;   // the constrained segment in the tests
constexpr LimbSegment kJ = LimbSegment::kRightLowerArm;  // the reference segment

SurfaceCapsule MakeCapsule(const glm::vec3& start, const glm::vec3& end, float radius) {
  SurfaceCapsule c;
  c.startWorld = start;
  c.endWorld = end;
  c.radius = radius;
  c.length = glm::length(end - start);
  c.frameWorld = FrameFromAxes(end - start, glm::vec3(0, 0, 1));
  return c;
}

// Every capsule far from the others (and from the two the test places), parallel to Y.
PosedSurface FarSurface() {
  PosedSurface s{};
  for (int k = 0; k < kLimbSegmentCount; ++k) {
    const glm::vec3 start(0.0f, 0.0f, 20.0f + 5.0f * k);
    s.capsules[k] = MakeCapsule(start, start + glm::vec3(0, -0.3f, 0), 0.04f);
  }
  return s;
}

void ExpectVecNear(const glm::vec3& a, const glm::vec3& b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

int PlaneIndex(LimbSegment i, LimbSegment j) { return EgocentricPlaneIndex(i, j); }

TEST(EgocentricPlanesTest, RelaxationWeightMatchesFigure3) {
  EXPECT_FLOAT_EQ(RelaxationWeight(0.0f), 0.5f);
  EXPECT_FLOAT_EQ(RelaxationWeight(1.0f), 2.0f / 3.0f);
  EXPECT_FLOAT_EQ(RelaxationWeight(-1.0f), 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(RelaxationWeight(3.0f), 8.0f / 9.0f);
  EXPECT_EQ(RelaxationWeight(-500.0f), 0.0f);  // 2^500 overflows: k is exactly 0, not NaN
  EXPECT_EQ(RelaxationWeight(500.0f), 1.0f);
}

TEST(EgocentricPlanesTest, RelaxationSigmaIsEquation3) {
  EXPECT_FLOAT_EQ(RelaxationSigma(1.0f / 3.0f, 2.0f / 3.0f), 1.0f / 3.0f);
  EXPECT_FLOAT_EQ(RelaxationSigma(0.5f, 0.5f), 0.5f);
  EXPECT_FLOAT_EQ(RelaxationSigma(0.8f, 0.2f), 0.8f);
  EXPECT_FLOAT_EQ(RelaxationSigma(0.0f, 0.0f), 0.5f);  // both underflowed
  EXPECT_FLOAT_EQ(RelaxationSigma(0.0f, 0.3f), 0.0f);
}

TEST(EgocentricPlanesTest, IndexCoversEveryOrderedPairOfOtherLimbs) {
  // Left upper arm (0): the six references are segments 2..7 in order.
  EXPECT_EQ(PlaneIndex(LimbSegment::kLeftUpperArm, LimbSegment::kRightUpperArm), 0);
  EXPECT_EQ(PlaneIndex(LimbSegment::kLeftUpperArm, LimbSegment::kRightLowerLeg), 5);
  // Right upper arm (2): references 0, 1, 4, 5, 6, 7.
  EXPECT_EQ(PlaneIndex(LimbSegment::kRightUpperArm, LimbSegment::kLeftUpperArm), 12);
  EXPECT_EQ(PlaneIndex(LimbSegment::kRightUpperArm, LimbSegment::kLeftUpperLeg), 14);
  EXPECT_EQ(PlaneIndex(LimbSegment::kLeftUpperArm, LimbSegment::kLeftLowerArm), -1);
  EXPECT_EQ(PlaneIndex(LimbSegment::kRightLowerLeg, LimbSegment::kRightLowerLeg), -1);
  int seen[kEgocentricPlaneCount] = {};
  for (int i = 0; i < kLimbSegmentCount; ++i) {
    for (int j = 0; j < kLimbSegmentCount; ++j) {
      const int index = PlaneIndex(static_cast<LimbSegment>(i), static_cast<LimbSegment>(j));
      if (i / 2 == j / 2) {
        EXPECT_EQ(index, -1);
        continue;
      }
      ASSERT_GE(index, 0);
      ASSERT_LT(index, kEgocentricPlaneCount);
      ++seen[index];
      EXPECT_EQ(Index(EgocentricPlaneConstrained(index)), i);
      EXPECT_EQ(Index(EgocentricPlaneReference(index)), j);
    }
  }
  for (int p = 0; p < kEgocentricPlaneCount; ++p) EXPECT_EQ(seen[p], 1) << p;
}

// Two parallel forearms along X: j on the X axis, i 0.3 above and shorter.
PosedSurface ParallelForearms() {
  PosedSurface s = FarSurface();
  s.capsules[Index(kJ)] = MakeCapsule({0, 0, 0}, {1, 0, 0}, 0.05f);
  s.capsules[Index(kI)] = MakeCapsule({0.2f, 0.3f, 0}, {0.8f, 0.3f, 0}, 0.04f);
  return s;
}

TEST(EgocentricPlanesTest, ParallelCapsulesGiveTheMidGapPlane) {
  const PosedSurface surface = ParallelForearms();
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&surface, &planes}.Run()));
  // Closest points: middle of the overlap, (0.5, 0.3, 0) on i and (0.5, 0, 0) on j. Distance
  // 0.3, gap 0.3 - 0.05 - 0.04 = 0.21: the plane is 0.05 + 0.105 = 0.155 above j's axis.
  const EgocentricPlane& ij = planes.planes[PlaneIndex(kI, kJ)];
  EXPECT_EQ(ij.constrained, Index(kI));
  EXPECT_EQ(ij.reference, Index(kJ));
  EXPECT_FALSE(ij.degenerate);
  EXPECT_NEAR(ij.axialFraction, 0.5f, 1e-6f);
  EXPECT_NEAR(ij.halfGapPerLength, 0.105f, 1e-6f);  // j has length 1
  ExpectVecNear(ij.sourceWorld.pointWorld, {0.5f, 0.155f, 0.0f}, 1e-6f);
  ExpectVecNear(ij.sourceWorld.normalWorld, {0, 1, 0}, 1e-6f);
  // In j's frame (y along +X, z = +Z, so x = y cross z = -Y): world +Y is local -X.
  ExpectVecNear(ij.normalReference, {-1, 0, 0}, 1e-6f);

  // The transposed plane, relative to i: same place, normal toward j, gap per i's length 0.6.
  const EgocentricPlane& ji = planes.planes[PlaneIndex(kJ, kI)];
  EXPECT_NEAR(ji.axialFraction, 0.5f, 1e-6f);
  EXPECT_NEAR(ji.halfGapPerLength, 0.105f / 0.6f, 1e-6f);
  ExpectVecNear(ji.sourceWorld.pointWorld, {0.5f, 0.155f, 0.0f}, 1e-6f);
  ExpectVecNear(ji.sourceWorld.normalWorld, {0, -1, 0}, 1e-6f);
}

TEST(EgocentricPlanesTest, SkewCapsulesUseTheClosestPointLine) {
  PosedSurface s = FarSurface();
  // j along X at the origin, i along Z at height 0.4 over x = 0.25: closest points (0.25, 0, 0)
  // on j (t = 0.25) and (0.25, 0.4, 0) on i.
  s.capsules[Index(kJ)] = MakeCapsule({0, 0, 0}, {1, 0, 0}, 0.05f);
  s.capsules[Index(kI)] = MakeCapsule({0.25f, 0.4f, -0.5f}, {0.25f, 0.4f, 0.5f}, 0.05f);
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&s, &planes}.Run()));
  const EgocentricPlane& ij = planes.planes[PlaneIndex(kI, kJ)];
  EXPECT_NEAR(ij.axialFraction, 0.25f, 1e-6f);
  ExpectVecNear(ij.sourceWorld.pointWorld, {0.25f, 0.2f, 0.0f}, 1e-6f);  // 0.05 + 0.3 / 2
  ExpectVecNear(ij.sourceWorld.normalWorld, {0, 1, 0}, 1e-6f);
}

TEST(EgocentricPlanesTest, IntersectingAxesFallBackToPerpendicularTowardTheMiddle) {
  PosedSurface s = FarSurface();
  // j along Z through the origin, i along X through the origin with its middle at x = 0.5.
  s.capsules[Index(kJ)] = MakeCapsule({0, 0, -0.5f}, {0, 0, 0.5f}, 0.05f);
  s.capsules[Index(kI)] = MakeCapsule({-0.5f, 0, 0}, {1.5f, 0, 0}, 0.03f);
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&s, &planes}.Run()));
  const EgocentricPlane& ij = planes.planes[PlaneIndex(kI, kJ)];
  EXPECT_TRUE(ij.degenerate);
  EXPECT_NEAR(ij.axialFraction, 0.5f, 1e-6f);
  ExpectVecNear(ij.sourceWorld.normalWorld, {1, 0, 0}, 1e-6f);
  // Distance 0: the "gap" is -0.08, the plane is at 0.05 - 0.04 = 0.01 from j's axis.
  ExpectVecNear(ij.sourceWorld.pointWorld, {0.01f, 0, 0}, 1e-6f);
  EXPECT_NEAR(ij.halfGapPerLength, -0.04f, 1e-6f);

  // i's middle on j's axis too: j's frame X.
  s.capsules[Index(kI)] = MakeCapsule({-0.5f, 0, 0}, {0.5f, 0, 0}, 0.03f);
  ASSERT_OK((ComputeEgocentricPlanes{&s, &planes}.Run()));
  const glm::vec3 frameX = SegmentFrameWorld(s.capsules[Index(kJ)]) * glm::vec3(1, 0, 0);
  ExpectVecNear(planes.planes[PlaneIndex(kI, kJ)].sourceWorld.normalWorld, frameX, 1e-6f);
}

TEST(EgocentricPlanesTest, DenormalisationUsesTargetRadiusAndLength) {
  const PosedSurface surface = ParallelForearms();
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&surface, &planes}.Run()));
  // Target j': along +Z from (1, 1, 1), length 2, radius 0.1; its frame: y = +Z, z from the
  // capsule frame's z. Offset = 0.1 + 0.105 * 2 = 0.31 along the local -X direction.
  const SurfaceCapsule target = MakeCapsule({1, 1, 1}, {1, 1, 3}, 0.1f);
  const WorldPlane plane = DenormaliseEgocentricPlane(planes.planes[PlaneIndex(kI, kJ)], target);
  const glm::vec3 normal = SegmentFrameWorld(target) * glm::vec3(-1, 0, 0);
  ExpectVecNear(plane.normalWorld, normal, 1e-6f);
  ExpectVecNear(plane.pointWorld, glm::vec3(1, 1, 2) + 0.31f * normal, 1e-5f);
}

// Rigid motion and uniform scale of the whole target surface move the relaxed planes alike.
TEST(EgocentricPlanesTest, RelaxedPlanesFollowASimilarityOfTheTarget) {
  PosedSurface source = ParallelForearms();
  source.capsules[Index(LimbSegment::kRightUpperLeg)] =
      MakeCapsule({0.3f, -0.2f, 0.1f}, {0.5f, -0.6f, 0.2f}, 0.06f);
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&source, &planes}.Run()));
  PosedSurface target = source;
  target.capsules[Index(kI)] = MakeCapsule({0.1f, 0.2f, 0.05f}, {0.7f, 0.35f, 0.0f}, 0.05f);
  RelaxedPlanes relaxed;
  ASSERT_OK((RelaxEgocentricPlanes{&target, &planes, &relaxed}.Run()));

  const glm::quat rotation = glm::angleAxis(0.7f, glm::normalize(glm::vec3(1, 2, -1)));
  const glm::vec3 translation(3, -1, 2);
  const float scale = 1.7f;
  PosedSurface moved = target;
  for (SurfaceCapsule& c : moved.capsules) {
    c.startWorld = rotation * (scale * c.startWorld) + translation;
    c.endWorld = rotation * (scale * c.endWorld) + translation;
    c.radius *= scale;
    c.length *= scale;
    c.frameWorld = rotation * c.frameWorld;
  }
  RelaxedPlanes movedRelaxed;
  ASSERT_OK((RelaxEgocentricPlanes{&moved, &planes, &movedRelaxed}.Run()));
  for (int p = 0; p < kEgocentricPlaneCount; ++p) {
    const RelaxedPlane& a = relaxed.relaxed[p];
    const RelaxedPlane& b = movedRelaxed.relaxed[p];
    EXPECT_NEAR(a.sigma, b.sigma, 1e-4f) << p;
    // d is scale-free (units of the radius); far capsules give large d: relative tolerance.
    EXPECT_NEAR(a.dPrime, b.dPrime, 2e-5f * (1.0f + std::fabs(a.dPrime))) << p;
    EXPECT_NEAR(a.dPlus, b.dPlus, 2e-5f * (1.0f + std::fabs(a.dPlus))) << p;
    ExpectVecNear(rotation * a.normalWorld, b.normalWorld, 1e-4f);
    // Same plane: the moved point lies on the moved plane.
    const glm::vec3 point = rotation * (scale * a.pointWorld) + translation;
    EXPECT_NEAR(glm::dot(b.normalWorld, point - b.pointWorld), 0.0f, 1e-3f) << p;
  }
}

glm::vec3 MirrorX(const glm::vec3& v) { return {-v.x, v.y, v.z}; }
int MirrorSegment(int s) { return s ^ 2; }  // left <-> right: 0 <-> 2, 1 <-> 3, 4 <-> 6, 5 <-> 7

PosedSurface MirrorSurface(const PosedSurface& surface) {
  PosedSurface m = surface;
  for (int s = 0; s < kLimbSegmentCount; ++s) {
    const SurfaceCapsule& c = surface.capsules[s];
    SurfaceCapsule& out = m.capsules[MirrorSegment(s)];
    out = c;
    out.startWorld = MirrorX(c.startWorld);
    out.endWorld = MirrorX(c.endWorld);
    out.frameWorld = glm::quat(c.frameWorld.w, c.frameWorld.x, -c.frameWorld.y, -c.frameWorld.z);
  }
  return m;
}

// A body-like asymmetric pose: mirroring it mirrors every plane, with left and right swapped.
TEST(EgocentricPlanesTest, MirroredSurfaceGivesMirroredPlanes) {
  PosedSurface source{};
  const glm::vec3 joints[8][2] = {
      {{0.18f, 1.4f, 0}, {0.24f, 1.12f, 0.1f}},  {{0.24f, 1.12f, 0.1f}, {-0.05f, 1.2f, 0.2f}},
      {{-0.18f, 1.4f, 0}, {-0.2f, 1.1f, 0.05f}}, {{-0.2f, 1.1f, 0.05f}, {0.1f, 1.15f, 0.18f}},
      {{0.1f, 0.9f, 0}, {0.14f, 0.5f, 0.1f}},    {{0.14f, 0.5f, 0.1f}, {0.12f, 0.08f, 0}},
      {{-0.1f, 0.9f, 0}, {-0.1f, 0.5f, -0.05f}}, {{-0.1f, 0.5f, -0.05f}, {-0.13f, 0.08f, 0}}};
  const float radii[8] = {0.05f, 0.04f, 0.055f, 0.042f, 0.07f, 0.05f, 0.072f, 0.052f};
  for (int s = 0; s < kLimbSegmentCount; ++s)
    source.capsules[s] = MakeCapsule(joints[s][0], joints[s][1], radii[s]);
  PosedSurface target = source;  // a different target pose: the right forearm lower
  target.capsules[3] = MakeCapsule({-0.2f, 1.1f, 0.05f}, {0.08f, 1.08f, 0.25f}, 0.045f);

  EgocentricPlanes planes, mirroredPlanes;
  RelaxedPlanes relaxed, mirroredRelaxed;
  const PosedSurface mirroredSource = MirrorSurface(source);
  const PosedSurface mirroredTarget = MirrorSurface(target);
  ASSERT_OK((ComputeEgocentricPlanes{&source, &planes}.Run()));
  ASSERT_OK((ComputeEgocentricPlanes{&mirroredSource, &mirroredPlanes}.Run()));
  ASSERT_OK((RelaxEgocentricPlanes{&target, &planes, &relaxed}.Run()));
  ASSERT_OK((RelaxEgocentricPlanes{&mirroredTarget, &mirroredPlanes, &mirroredRelaxed}.Run()));
  for (int p = 0; p < kEgocentricPlaneCount; ++p) {
    const int i = Index(EgocentricPlaneConstrained(p));
    const int j = Index(EgocentricPlaneReference(p));
    const int q = EgocentricPlaneIndex(static_cast<LimbSegment>(MirrorSegment(i)),
                                       static_cast<LimbSegment>(MirrorSegment(j)));
    const EgocentricPlane& a = planes.planes[p];
    const EgocentricPlane& b = mirroredPlanes.planes[q];
    EXPECT_NEAR(a.axialFraction, b.axialFraction, 1e-5f) << p;
    EXPECT_NEAR(a.halfGapPerLength, b.halfGapPerLength, 1e-5f) << p;
    ExpectVecNear(MirrorX(a.sourceWorld.pointWorld), b.sourceWorld.pointWorld, 1e-5f);
    ExpectVecNear(MirrorX(a.sourceWorld.normalWorld), b.sourceWorld.normalWorld, 1e-5f);
    const RelaxedPlane& ra = relaxed.relaxed[p];
    const RelaxedPlane& rb = mirroredRelaxed.relaxed[q];
    EXPECT_NEAR(ra.sigma, rb.sigma, 1e-5f) << p;
    ExpectVecNear(MirrorX(ra.normalWorld), rb.normalWorld, 1e-5f);
    ExpectVecNear(MirrorX(ra.pointWorld), rb.pointWorld, 1e-5f);
  }
}

// Relaxes the (i|j) plane of the parallel source on a target where j' stays and i' moves.
RelaxedPlane RelaxOnTarget(const SurfaceCapsule& iTarget, RelaxedPlanes* all) {
  PosedSurface source = FarSurface();
  source.capsules[Index(kJ)] = MakeCapsule({0, 0, 0}, {1, 0, 0}, 0.05f);
  source.capsules[Index(kI)] = MakeCapsule({0, 0.3f, 0}, {1, 0.3f, 0}, 0.05f);
  EgocentricPlanes planes;
  EXPECT_OK((ComputeEgocentricPlanes{&source, &planes}.Run()));
  PosedSurface target = source;
  target.capsules[Index(kI)] = iTarget;
  EXPECT_OK((RelaxEgocentricPlanes{&target, &planes, all}.Run()));
  return all->relaxed[PlaneIndex(kI, kJ)];
}

TEST(EgocentricPlanesTest, SameConfigurationRelaxesBetweenTheTwoParallelPlanes) {
  RelaxedPlanes all;
  const RelaxedPlane r = RelaxOnTarget(MakeCapsule({0, 0.3f, 0}, {1, 0.3f, 0}, 0.05f), &all);
  // ep' is y = 0.15 (d' = (0.3 - 0.15 - 0.05) / 0.05 = 2), ep+ is j's tangent y = 0.05
  // (d+ = (0.3 - 0.05 - 0.05) / 0.05 = 4): both satisfied, sigma = k(2) / (k(2) + k(4)).
  EXPECT_NEAR(r.dPrime, 2.0f, 1e-4f);
  EXPECT_NEAR(r.dPlus, 4.0f, 1e-4f);
  const float sigma = 0.8f / (0.8f + 16.0f / 17.0f);
  EXPECT_NEAR(r.sigma, sigma, 1e-5f);
  ExpectVecNear(r.normalWorld, {0, 1, 0}, 1e-5f);
  EXPECT_NEAR(r.pointWorld.y, sigma * 0.15f + (1 - sigma) * 0.05f, 1e-5f);
  ExpectVecNear(all.safe[PlaneIndex(kI, kJ)].normalWorld, {0, 1, 0}, 1e-6f);
  EXPECT_NEAR(all.safe[PlaneIndex(kI, kJ)].pointWorld.y, 0.05f, 1e-6f);
}

TEST(EgocentricPlanesTest, PenetratingTargetTakesMostlyTheSafePlane) {
  RelaxedPlanes all;
  // i' sunk into j' (axes 0.08 apart, radii 0.05): d' = (0.08 - 0.15 - 0.05) / 0.05 = -2.4,
  // d+ = (0.08 - 0.05 - 0.05) / 0.05 = -0.4.
  const RelaxedPlane r = RelaxOnTarget(MakeCapsule({0, 0.08f, 0}, {1, 0.08f, 0}, 0.05f), &all);
  EXPECT_NEAR(r.dPrime, -2.4f, 1e-4f);
  EXPECT_NEAR(r.dPlus, -0.4f, 1e-4f);
  const float kPrime = 1.0f / (1.0f + std::pow(2.0f, 2.4f));
  const float kPlus = 1.0f / (1.0f + std::pow(2.0f, 0.4f));
  const float sigma = kPrime / (kPrime + kPlus);
  EXPECT_NEAR(r.sigma, sigma, 1e-5f);
  EXPECT_LT(r.sigma, 0.3f);
  EXPECT_NEAR(r.pointWorld.y, 0.05f + sigma * 0.1f, 1e-5f);
}

TEST(EgocentricPlanesTest, Figure2TiltedTargetViolatesEpPrimeButNotTheRelaxedPlane) {
  RelaxedPlanes all;
  // Fig. 2b: i' beyond j's end, going down steeply (from (0.9, 0.6) to (1.3, 0)): it is on the
  // right side of j' but pokes through ep' (y = 0.15): d' = (0 - 0.15 - 0.05) / 0.05 = -4.
  const SurfaceCapsule iTarget = MakeCapsule({0.9f, 0.6f, 0}, {1.3f, 0, 0}, 0.05f);
  const RelaxedPlane r = RelaxOnTarget(iTarget, &all);
  EXPECT_NEAR(r.dPrime, -4.0f, 1e-4f);
  // Fig. 2c: ep'_{j|i} carried by i' has normal -(0.6, 0.4) / |.|, so ep+ has n+ = (0.6, 0.4)
  // / 0.72111, tangent to j' at its end: offset n+ . (1, 0, 0) + 0.05.
  const float norm = std::sqrt(0.52f);
  const glm::vec3 nPlus(0.6f / norm, 0.4f / norm, 0.0f);
  const float offsetPlus = nPlus.x + 0.05f;
  const WorldPlane& plus = all.safe[PlaneIndex(kI, kJ)];
  ExpectVecNear(plus.normalWorld, nPlus, 1e-5f);
  EXPECT_NEAR(glm::dot(plus.normalWorld, plus.pointWorld), offsetPlus, 1e-5f);
  // Fig. 2d: i' is parallel to ep+: d+ = (n+ . (0.9, 0.6) - offset - 0.05) / 0.05 = 2.99237.
  const float dPlus = (0.78f / norm - offsetPlus - 0.05f) / 0.05f;
  EXPECT_NEAR(r.dPlus, dPlus, 1e-3f);
  const float kPrime = 1.0f / 17.0f;
  const float kPlus = 1.0f / (1.0f + std::pow(2.0f, -dPlus));
  const float sigma = kPrime / (kPrime + kPlus);
  EXPECT_NEAR(r.sigma, sigma, 1e-4f);
  EXPECT_LT(r.sigma, 0.07f);
  // Fig. 2e: the blend of the plane equations, which i' does not violate.
  const glm::vec3 blend = sigma * glm::vec3(0, 1, 0) + (1 - sigma) * nPlus;
  ExpectVecNear(r.normalWorld, glm::normalize(blend), 1e-4f);
  const float offset = (sigma * 0.15f + (1 - sigma) * offsetPlus) / glm::length(blend);
  EXPECT_NEAR(glm::dot(r.normalWorld, r.pointWorld), offset, 1e-4f);
  WorldPlane relaxedPlane{r.pointWorld, r.normalWorld};
  EXPECT_GT(CapsuleSignedDistance(iTarget, relaxedPlane), 0.0f);
  EXPECT_LT(CapsuleSignedDistance(iTarget, all.denormalised[PlaneIndex(kI, kJ)]), 0.0f);
}

TEST(EgocentricPlanesTest, UprightTargetKeepsEpPrimeWhenEpPlusIsMeaningless) {
  RelaxedPlanes all;
  // i' stands upright over j's middle: ep' (y = 0.15) is satisfied (d' = 2) but ep+ (from i's
  // turned frame: normal -X, tangent x = -0.05) is far violated (d+ = -12): sigma ~ 1.
  const RelaxedPlane r = RelaxOnTarget(MakeCapsule({0.5f, 0.3f, 0}, {0.5f, 1.3f, 0}, 0.05f), &all);
  EXPECT_NEAR(r.dPrime, 2.0f, 1e-4f);
  EXPECT_NEAR(r.dPlus, -12.0f, 1e-3f);
  EXPECT_NEAR(r.sigma, 0.8f / (0.8f + 1.0f / 4097.0f), 1e-5f);
  EXPECT_GT(r.sigma, 0.999f);
}

// No popping: as i' turns about j's middle (through the over-constrained Fig. 2 situation and
// beyond), the relaxed plane and sigma change by small steps.
TEST(EgocentricPlanesTest, RelaxedPlaneIsContinuousAsTheTargetTurns) {
  float maxSigmaStep = 0.0f;
  float maxNormalStep = 0.0f;
  float maxOffsetStep = 0.0f;
  RelaxedPlane previous;
  for (int k = 0; k <= 180; ++k) {
    const float angle = (-80.0f + k * (160.0f / 180.0f)) * 3.14159265f / 180.0f;
    const glm::vec3 direction(std::cos(angle), std::sin(angle), 0.0f);
    const glm::vec3 centre(0.5f, 0.3f, 0.0f);
    RelaxedPlanes all;
    const RelaxedPlane r = RelaxOnTarget(
        MakeCapsule(centre - 0.5f * direction, centre + 0.5f * direction, 0.05f), &all);
    if (k > 0) {
      maxSigmaStep = std::max(maxSigmaStep, std::fabs(r.sigma - previous.sigma));
      maxNormalStep = std::max(maxNormalStep, glm::length(r.normalWorld - previous.normalWorld));
      maxOffsetStep =
          std::max(maxOffsetStep, std::fabs(glm::dot(r.normalWorld, r.pointWorld) -
                                            glm::dot(previous.normalWorld, previous.pointWorld)));
    }
    previous = r;
  }
  // 0.9 degree steps: a smooth plane moves by about 0.016 rad per step.
  EXPECT_LT(maxSigmaStep, 0.05f);
  EXPECT_LT(maxNormalStep, 0.05f);
  EXPECT_LT(maxOffsetStep, 0.02f);
}

TEST(EgocentricPlanesTest, OppositeNormalsAtEqualWeightsKeepOneOfThePlanes) {
  RelaxedPlanes all;
  // i' reversed end for end: its frame turns half a turn, so ep'_{j|i} points up and ep+ down
  // (n+ = -n'). At y = 0.05: d' = (0.05 - 0.15 - 0.05) / 0.05 = -3 and
  // d+ = (-0.05 - 0.05 - 0.05) / 0.05 = -3, sigma = 1/2: the blended normal vanishes.
  const RelaxedPlane r = RelaxOnTarget(MakeCapsule({1, 0.05f, 0}, {0, 0.05f, 0}, 0.05f), &all);
  ExpectVecNear(all.safe[PlaneIndex(kI, kJ)].normalWorld, {0, -1, 0}, 1e-6f);
  EXPECT_NEAR(r.dPrime, -3.0f, 1e-4f);
  EXPECT_NEAR(r.dPlus, -3.0f, 1e-4f);
  EXPECT_NEAR(r.sigma, 0.5f, 1e-4f);
  // Either plane, whole (never a NaN or a zero normal).
  EXPECT_NEAR(glm::length(r.normalWorld), 1.0f, 1e-5f);
  const float offset = glm::dot(r.normalWorld, r.pointWorld);
  if (r.normalWorld.y > 0.0f) {
    ExpectVecNear(r.normalWorld, {0, 1, 0}, 1e-5f);
    EXPECT_NEAR(offset, 0.15f, 1e-5f);
  } else {
    ExpectVecNear(r.normalWorld, {0, -1, 0}, 1e-5f);
    EXPECT_NEAR(offset, 0.05f, 1e-5f);
  }
}

TEST(EgocentricPlanesTest, PlanesConstrainingSegmentReturnsItsSix) {
  RelaxedPlanes all;
  RelaxOnTarget(MakeCapsule({0, 0.3f, 0}, {1, 0.3f, 0}, 0.05f), &all);
  const RelaxedPlane* six[kPlanesPerSegment];
  PlanesConstrainingSegment(all, LimbSegment::kRightUpperLeg, six);
  const int expectedReference[kPlanesPerSegment] = {0, 1, 2, 3, 4, 5};
  for (int k = 0; k < kPlanesPerSegment; ++k) {
    ASSERT_NE(six[k], nullptr);
    EXPECT_EQ(six[k]->constrained, Index(LimbSegment::kRightUpperLeg));
    EXPECT_EQ(six[k]->reference, expectedReference[k]);
  }
}

TEST(EgocentricPlanesTest, ComputeValidateListsEveryFailure) {
  EgocentricPlanes planes;
  const Status both = ComputeEgocentricPlanes{}.Validate();
  EXPECT_FALSE(both.ok());
  EXPECT_NE(both.message().find("surface is null"), std::string::npos);
  EXPECT_NE(both.message().find("output is null"), std::string::npos);

  PosedSurface bad = FarSurface();
  bad.capsules[3].endWorld.x = std::nanf("");
  bad.capsules[5].radius = -1.0f;
  const Status s = ComputeEgocentricPlanes{&bad, &planes}.Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("rightLowerArm is not finite"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("leftLowerLeg has a negative radius"), std::string::npos);
}

TEST(EgocentricPlanesTest, RelaxValidateRejectsBadInputs) {
  const PosedSurface surface = ParallelForearms();
  EgocentricPlanes planes;
  ASSERT_OK((ComputeEgocentricPlanes{&surface, &planes}.Run()));
  RelaxedPlanes out;

  const Status nulls = RelaxEgocentricPlanes{}.Validate();
  EXPECT_NE(nulls.message().find("planes is null"), std::string::npos);

  PosedSurface zeroRadius = surface;
  zeroRadius.capsules[0].radius = 0.0f;
  const Status r = RelaxEgocentricPlanes{&zeroRadius, &planes, &out}.Validate();
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message().find("leftUpperArm needs a positive radius"), std::string::npos);

  EgocentricPlanes swapped = planes;
  swapped.planes[7].reference = 0;
  swapped.planes[9].normalReference = glm::vec3(2, 0, 0);
  const Status p = RelaxEgocentricPlanes{&surface, &swapped, &out}.Validate();
  EXPECT_FALSE(p.ok());
  EXPECT_NE(p.message().find("plane 7 has segments"), std::string::npos) << p.message();
  EXPECT_NE(p.message().find("plane 9 has a non-unit normal"), std::string::npos);
}

}  // namespace
}  // namespace egomap
