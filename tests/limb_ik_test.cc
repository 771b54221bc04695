// Analytic limb IK (METHOD.md section 7, Appendix C), hand-computed.
#include "engine/limb_ik.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/geometry.h"
#include "test_util.h"

namespace egomap {
namespace {

constexpr float kDeg = 3.14159265358979f / 180.0f;

void ExpectVecNear(const glm::vec3& a, const glm::vec3& b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

void ExpectQuatNear(const glm::quat& a, const glm::quat& b, float tolerance) {
  EXPECT_NEAR(std::fabs(glm::dot(a, b)), 1.0f, tolerance) << "quaternions differ";
}

// Upper bone 0.3 along +Y from the origin, lower bone 0.25 along +X (l1 = 0.3, l2 = 0.25).
LimbIkProblem BaseProblem() {
  LimbIkProblem p;
  p.rootWorld = {0, 0, 0};
  p.midWorld = {0, 0.3f, 0};
  p.endWorld = {0.25f, 0.3f, 0};
  p.upperRotationWorld = FrameFromAxes(p.midWorld - p.rootWorld, {0, 0, 1});
  p.lowerRotationWorld = FrameFromAxes(p.endWorld - p.midWorld, {0, 0, 1});
  p.endRotationWorld =
      glm::angleAxis(0.3f, glm::normalize(glm::vec3(1, 1, 0))) * p.lowerRotationWorld;
  // End target on +X at 0.4: circle centre at a = (0.09 - 0.0625 + 0.16) / 0.8 = 0.234375,
  // radius R = sqrt(0.09 - a^2) = 0.18726548. Mid target toward +Z: preferred mid (a, 0, R).
  p.endTargetWorld = {0.4f, 0, 0};
  p.midTargetWorld = {0.1f, 0, 0.5f};
  p.upperRadius = 0.04f;
  p.lowerRadius = 0.03f;
  return p;
}
constexpr float kCentre = 0.234375f;
constexpr float kCircleRadius = 0.18726548f;

LimbIkSolution Solve(const LimbIkProblem& p) {
  LimbIkSolution s;
  const Status status = SolveLimbIk{&p, &s}.Run();
  EXPECT_TRUE(status.ok()) << status.message();
  return s;
}

void ExpectBoneLengths(const LimbIkProblem& p, const LimbIkSolution& s) {
  EXPECT_NEAR(glm::length(s.midWorld - p.rootWorld), glm::length(p.midWorld - p.rootWorld), 1e-5f);
  EXPECT_NEAR(glm::length(s.endWorld - s.midWorld), glm::length(p.endWorld - p.midWorld), 1e-5f);
}

// Mid on the circle at swivel theta from +Z (positive turns toward v = X cross Z = -Y).
glm::vec3 MidAtSwivel(float theta) {
  return {kCentre, -kCircleRadius * std::sin(theta), kCircleRadius * std::cos(theta)};
}

RelaxedPlane MakePlane(const glm::vec3& normal, float bound, float radius) {
  // n . x >= bound for the joint  <=>  plane point p with n . p = bound - radius.
  RelaxedPlane plane;
  plane.normalWorld = glm::normalize(normal);
  plane.pointWorld = (bound - radius) * plane.normalWorld;
  return plane;
}

TEST(LimbIkTest, IkBlendGammaIsAppendixC) {
  EXPECT_FLOAT_EQ(IkBlendGamma(3.0f, 1.0f), 0.25f);
  EXPECT_FLOAT_EQ(IkBlendGamma(1.0f, 3.0f), 0.75f);
  EXPECT_FLOAT_EQ(IkBlendGamma(2.0f, 0.0f), 0.0f);
  EXPECT_FLOAT_EQ(IkBlendGamma(0.0f, 2.0f), 1.0f);
  EXPECT_FLOAT_EQ(IkBlendGamma(0.0f, 0.0f), 0.0f);  // 0/0: the standard solution
}

TEST(LimbIkTest, StandardReachesTheTargetAtThePreferredSwivel) {
  const LimbIkProblem p = BaseProblem();
  const LimbIkSolution s = Solve(p);
  ExpectVecNear(s.endWorld, p.endTargetWorld, 1e-5f);
  ExpectVecNear(s.midWorld, {kCentre, 0, kCircleRadius}, 1e-5f);
  ExpectBoneLengths(p, s);
  EXPECT_NEAR(s.swivel, 0.0f, 1e-6f);
  EXPECT_FALSE(s.reachClamped);
  EXPECT_TRUE(s.constraintsSatisfied);
  // The bones' rotations carry their directions: upper +Y -> (mid - root).
  ExpectVecNear(s.upperRotationWorld * glm::conjugate(p.upperRotationWorld) * glm::vec3(0, 1, 0),
                glm::normalize(s.midWorld - p.rootWorld), 1e-5f);
}

TEST(LimbIkTest, MidTargetOnTheAxisKeepsTheCurrentSwivel) {
  LimbIkProblem p = BaseProblem();
  p.midTargetWorld = {0.2f, 0, 0};  // on the root-end axis
  // The current mid (0, 0.3, 0) is on the +Y side of the axis.
  const LimbIkSolution s = Solve(p);
  ExpectVecNear(s.midWorld, {kCentre, kCircleRadius, 0}, 1e-5f);
  ExpectVecNear(s.endWorld, p.endTargetWorld, 1e-5f);
}

TEST(LimbIkTest, TargetOutOfReachClampsAlongTheDirection) {
  LimbIkProblem p = BaseProblem();
  p.endTargetWorld = glm::vec3(2, 1, 2) / 3.0f * 3.0f;  // 3 m away, direction (2, 1, 2) / 3
  const LimbIkSolution s = Solve(p);
  EXPECT_TRUE(s.reachClamped);
  const glm::vec3 direction = glm::vec3(2, 1, 2) / 3.0f;
  ExpectVecNear(glm::normalize(s.endWorld), direction, 1e-5f);
  // The soft clamp approaches full reach exponentially: 3 m is many bands beyond.
  EXPECT_NEAR(glm::length(s.endWorld), 0.55f, 1e-5f);
  ExpectBoneLengths(p, s);
}

TEST(LimbIkTest, TooCloseTargetClampsToTheInnerShell) {
  LimbIkProblem p = BaseProblem();
  p.endTargetWorld = {0.0f, 0.0f, 0.001f};  // inside |l1 - l2| = 0.05
  const LimbIkSolution s = Solve(p);
  EXPECT_TRUE(s.reachClamped);
  EXPECT_GT(glm::length(s.endWorld), 0.05f);
  EXPECT_LT(glm::length(s.endWorld), 0.05f + 0.0055f);
  ExpectVecNear(glm::normalize(s.endWorld), {0, 0, 1}, 1e-4f);
  ExpectBoneLengths(p, s);
}

TEST(LimbIkTest, ContinuousAcrossFullExtension) {
  LimbIkProblem p = BaseProblem();
  // Sweep the target 1 mm at a time from 3 cm inside to 3 cm beyond full reach (0.55).
  LimbIkSolution previous{};
  float maxMidStep = 0.0f;
  float maxEndStep = 0.0f;
  for (int step = 0; step <= 60; ++step) {
    p.endTargetWorld = {0.52f + 0.001f * step, 0, 0};
    const LimbIkSolution s = Solve(p);
    if (step > 0) {
      maxMidStep = std::max(maxMidStep, glm::length(s.midWorld - previous.midWorld));
      maxEndStep = std::max(maxEndStep, glm::length(s.endWorld - previous.endWorld));
    }
    EXPECT_LT(glm::length(s.endWorld), 0.55f);  // never snaps straight
    previous = s;
  }
  EXPECT_LE(maxEndStep, 0.00101f);
  // A hard clamp would move the elbow by sqrt(2 l1 l2 / L * 1 mm) = 12 mm in the last millimetre.
  EXPECT_LT(maxMidStep, 0.005f);
}

// Deep in the outer soft-reach band the end stops short of full reach by width * exp(-x), below
// one float ulp of the reach for x > 10, and the mid circle's radius, sqrt(2 l1 l2 (L - D) / L),
// is still 1e-4 m there: it must come out of the band's shortfall, not of l1^2 - along^2, which
// cancels to rounding noise (native and WebAssembly elbows differed by 2e-5 m on a straight arm).
TEST(LimbIkTest, MidCircleRadiusIsAccurateDeepInTheReachBand) {
  const double l1 = 0.3, l2 = 0.25, reach = l1 + l2;
  const double width = 0.01 * reach;  // kIkSoftReachFraction * reach
  const double hi = reach - width;    // the current extension, 0.39, is inside
  const double tiny = 1e-6 * reach;   // dead band, subtracted from the target distance
  for (double x = 9.0; x <= 15.0; x += 0.25) {
    LimbIkProblem p = BaseProblem();
    p.gamma = 0.0f;  // the standard solution alone
    const float targetDistance = static_cast<float>(hi + tiny + x * width);
    p.endTargetWorld = {targetDistance, 0, 0};
    const double shortfall = width * std::exp(-(targetDistance - tiny - hi) / width);
    const double distance = reach - shortfall;
    const double along = (l1 * l1 - l2 * l2 + distance * distance) / (2.0 * distance);
    const double radius = std::sqrt(l1 * l1 - along * along);
    const LimbIkSolution s = Solve(p);
    // Mid target toward +Z: the mid at (along, 0, radius), radius 4.3e-4 m (x = 9) to 2.1e-5 m.
    EXPECT_NEAR(s.midWorld.z, radius, 1e-4 * radius) << "x = " << x;
    EXPECT_NEAR(s.midWorld.y, 0.0f, 1e-7f) << "x = " << x;
  }
}

// Targets at the current joints give the current pose back, also for a limb 99.7 % extended,
// inside the soft-clamp band (source = target must return the source motion).
TEST(LimbIkTest, CurrentPoseIsAFixedPointEvenNearFullExtension) {
  for (float bend : {0.8f, 0.1f, 0.02f, 0.0f}) {
    LimbIkProblem p = BaseProblem();
    p.midWorld = {0.3f, 0, 0};
    p.endWorld = p.midWorld + 0.25f * glm::vec3(std::cos(bend), std::sin(bend), 0.0f);
    p.lowerRotationWorld = FrameFromAxes(p.endWorld - p.midWorld, {0, 0, 1});
    p.upperRotationWorld = FrameFromAxes(p.midWorld - p.rootWorld, {0, 0, 1});
    p.midTargetWorld = p.midWorld;
    p.endTargetWorld = p.endWorld;
    for (float gamma : {0.0f, 0.4f, 1.0f}) {
      p.gamma = gamma;
      const LimbIkSolution s = Solve(p);
      ExpectVecNear(s.midWorld, p.midWorld, 2e-5f);
      ExpectVecNear(s.endWorld, p.endWorld, 2e-5f);
      EXPECT_LT(AngleOf(glm::conjugate(s.upperRotationWorld) * p.upperRotationWorld), 1e-4f)
          << bend << " " << gamma;
      EXPECT_LT(AngleOf(glm::conjugate(s.lowerRotationWorld) * p.lowerRotationWorld), 1e-4f)
          << bend << " " << gamma;
      EXPECT_FALSE(s.reachClamped) << bend;
    }
  }
}

TEST(LimbIkTest, ReversedPutsTheMidExactlyAtAReachableMidTarget) {
  LimbIkProblem p = BaseProblem();
  p.gamma = 1.0f;
  p.midTargetWorld = glm::vec3(0.6f, 0.0f, 0.8f) * 0.3f;  // |.| = l1
  p.endTargetWorld = {0.5f, -0.3f, 0.24f};
  const LimbIkSolution s = Solve(p);
  ExpectVecNear(s.midWorld, p.midTargetWorld, 1e-5f);
  // The lower bone aims at the end target: (0.5, -0.3, 0.24) - (0.18, 0, 0.24) = (0.32, -0.3, 0).
  const glm::vec3 aim = glm::normalize(glm::vec3(0.32f, -0.3f, 0.0f));
  ExpectVecNear(s.endWorld, p.midTargetWorld + 0.25f * aim, 1e-5f);
}

TEST(LimbIkTest, ReversedProjectsTheMidTargetOnItsSphere) {
  LimbIkProblem p = BaseProblem();
  p.gamma = 1.0f;
  p.midTargetWorld = {0.0f, 0.0f, 2.0f};
  const LimbIkSolution s = Solve(p);
  ExpectVecNear(s.midWorld, {0, 0, 0.3f}, 1e-5f);
  ExpectBoneLengths(p, s);
}

TEST(LimbIkTest, GammaBlendsStandardToReversedInJointAngleSpace) {
  LimbIkProblem p = BaseProblem();
  p.midTargetWorld = glm::vec3(0, 0.6f, 0.8f) * 0.3f;
  p.gamma = 0.0f;
  const LimbIkSolution standard = Solve(p);
  p.gamma = 1.0f;
  const LimbIkSolution reversed = Solve(p);
  ExpectVecNear(standard.endWorld, p.endTargetWorld, 1e-5f);
  ExpectVecNear(reversed.midWorld, p.midTargetWorld, 1e-5f);
  p.gamma = 0.5f;
  const LimbIkSolution half = Solve(p);
  ExpectBoneLengths(p, half);
  // Upper bone: global slerp, halfway between the two.
  ExpectQuatNear(
      half.upperRotationWorld,
      glm::slerp(standard.upperRotationWorld,
                 SameHemisphere(reversed.upperRotationWorld, standard.upperRotationWorld), 0.5f),
      1e-5f);
  // Lower bone: slerp of its rotation local to the upper bone.
  const glm::quat localStandard =
      glm::conjugate(standard.upperRotationWorld) * standard.lowerRotationWorld;
  const glm::quat localReversed =
      glm::conjugate(reversed.upperRotationWorld) * reversed.lowerRotationWorld;
  ExpectQuatNear(glm::conjugate(half.upperRotationWorld) * half.lowerRotationWorld,
                 glm::slerp(localStandard, SameHemisphere(localReversed, localStandard), 0.5f),
                 1e-5f);
  // Between the two mid positions, at neither.
  EXPECT_GT(glm::length(half.midWorld - standard.midWorld), 1e-3f);
  EXPECT_GT(glm::length(half.midWorld - reversed.midWorld), 1e-3f);
}

TEST(LimbIkTest, EndOrientationFromTargetOrKeptRelativeToParent) {
  LimbIkProblem p = BaseProblem();
  const LimbIkSolution kept = Solve(p);
  ExpectQuatNear(glm::conjugate(kept.lowerRotationWorld) * kept.endRotationWorld,
                 glm::conjugate(p.lowerRotationWorld) * p.endRotationWorld, 1e-6f);
  p.hasEndTargetRotation = true;
  p.endTargetRotationWorld = glm::angleAxis(1.0f, glm::vec3(0, 0, 1));
  ExpectQuatNear(Solve(p).endRotationWorld, p.endTargetRotationWorld, 1e-6f);
}

TEST(LimbIkTest, RotationsKeepTheBoneTwist) {
  // The upper rotation is the minimal rotation of the bone direction times the current one.
  const LimbIkProblem p = BaseProblem();
  const LimbIkSolution s = Solve(p);
  const glm::vec3 from = glm::normalize(p.midWorld - p.rootWorld);
  const glm::vec3 to = glm::normalize(s.midWorld - p.rootWorld);
  ExpectQuatNear(s.upperRotationWorld, RotationBetween(from, to) * p.upperRotationWorld, 1e-5f);
}

// Upper plane n = (0, 0.6, -0.8), n . mid >= -0.1: on the circle
// -0.8 R cos(t) - 0.6 R sin(t) >= -0.1, i.e. cos(t - 36.87 deg) <= 0.1 / R: the preferred swivel
// 0 is infeasible; the nearest arc end is t = atan2(0.6, 0.8) - acos(0.1 / R) = -20.857 deg.
float ExpectedConstrainedSwivel() {
  return std::atan2(0.6f, 0.8f) - std::acos(0.1f / kCircleRadius);
}

TEST(LimbIkTest, UpperPlaneMovesTheSwivelToTheArcEnd) {
  LimbIkProblem p = BaseProblem();
  const RelaxedPlane plane = MakePlane({0, 0.6f, -0.8f}, -0.1f, p.upperRadius);
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  const LimbIkSolution s = Solve(p);
  const float expected = ExpectedConstrainedSwivel();
  EXPECT_NEAR(expected, -20.857f * kDeg, 1e-4f);
  EXPECT_NEAR(s.swivel, expected, 1e-4f);
  ExpectVecNear(s.midWorld, MidAtSwivel(expected), 1e-5f);
  ExpectVecNear(s.endWorld, p.endTargetWorld, 1e-5f);
  EXPECT_NEAR(glm::dot(plane.normalWorld, s.midWorld - plane.pointWorld), p.upperRadius, 1e-5f);
  EXPECT_TRUE(s.constraintsSatisfied);
  EXPECT_EQ(s.loosenedPlaneCount, 0);
}

TEST(LimbIkTest, LowerPlaneMovesTheSwivelToTheArcEnd) {
  LimbIkProblem p = BaseProblem();
  const RelaxedPlane plane = MakePlane({0, 0.6f, -0.8f}, -0.1f, p.lowerRadius);
  p.lowerPlanes[0] = &plane;
  p.lowerPlaneCount = 1;
  const LimbIkSolution s = Solve(p);
  EXPECT_NEAR(s.swivel, ExpectedConstrainedSwivel(), 1e-4f);
  EXPECT_NEAR(glm::dot(plane.normalWorld, s.midWorld - plane.pointWorld), p.lowerRadius, 1e-5f);
  EXPECT_TRUE(s.constraintsSatisfied);
}

TEST(LimbIkTest, PlaneViolatedByTheRootIsLoosenedToTheRoot) {
  LimbIkProblem p = BaseProblem();
  // n = (0, 0.3, 1) / |.|, n . x >= 0.1: the root (n . root = 0) violates it, so the mid only has
  // to do no worse than the root: n . mid >= 0.
  const glm::vec3 n = glm::normalize(glm::vec3(0, 0.3f, 1));
  const RelaxedPlane plane = MakePlane(n, 0.1f, p.upperRadius);
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  const LimbIkSolution kept = Solve(p);  // preferred mid (a, 0, R): n . mid > 0, kept
  EXPECT_NEAR(kept.swivel, 0.0f, 1e-6f);
  EXPECT_EQ(kept.loosenedPlaneCount, 1);
  EXPECT_TRUE(kept.constraintsSatisfied);
  // Mid target toward -Z: u = -Z, v = X cross u = +Y, mid(t) = C + R (-cos t Z + sin t Y);
  // n . mid >= 0  <=>  0.3 sin t >= cos t: the arc starts at t = atan2(1, 0.3) = 73.3 deg.
  p.midTargetWorld = {0.1f, 0, -0.5f};
  const LimbIkSolution moved = Solve(p);
  EXPECT_NEAR(moved.swivel, std::atan2(1.0f, 0.3f), 1e-4f);
  EXPECT_NEAR(glm::dot(n, moved.midWorld), 0.0f, 1e-5f);
  EXPECT_TRUE(moved.constraintsSatisfied);
}

TEST(LimbIkTest, NoJumpWhenTheRootCrossesAPlane) {
  // Slide the plane above from "satisfied by the root" to "violated by the root": dropping it
  // would send the mid back to the preferred swivel at once (0.24 m); loosening is continuous.
  LimbIkProblem p = BaseProblem();
  p.midTargetWorld = {0.1f, 0, -0.5f};
  const glm::vec3 n = glm::normalize(glm::vec3(0, 0.3f, 1));
  RelaxedPlane plane;
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  glm::vec3 previous(0.0f);
  float maxStep = 0.0f;
  for (int k = 0; k <= 100; ++k) {
    plane = MakePlane(n, -0.05f + 0.001f * k, p.upperRadius);
    const LimbIkSolution s = Solve(p);
    if (k > 0) maxStep = std::max(maxStep, glm::length(s.midWorld - previous));
    previous = s.midWorld;
  }
  EXPECT_LT(maxStep, 0.005f);
}

TEST(LimbIkTest, InfeasiblePlanesPickTheMaxMinSlackSwivel) {
  LimbIkProblem p = BaseProblem();
  // |z| <= 0.06 and |y| <= 0.08 (roughly) cannot hold on a circle of radius 0.187 around X.
  const RelaxedPlane planes[4] = {
      MakePlane({0, 0, 1}, -0.05f, p.upperRadius), MakePlane({0, 0, -1}, -0.06f, p.upperRadius),
      MakePlane({0, 1, 0}, -0.07f, p.lowerRadius), MakePlane({0, -1, 0}, -0.08f, p.lowerRadius)};
  p.upperPlanes[0] = &planes[0];
  p.upperPlanes[1] = &planes[1];
  p.lowerPlanes[0] = &planes[2];
  p.lowerPlanes[1] = &planes[3];
  p.upperPlaneCount = 2;
  p.lowerPlaneCount = 2;
  const LimbIkSolution s = Solve(p);
  EXPECT_FALSE(s.constraintsSatisfied);
  auto minSlack = [&](const glm::vec3& mid) {
    float m = 1e9f;
    for (int k = 0; k < 4; ++k) {
      const float radius = k < 2 ? p.upperRadius : p.lowerRadius;
      m = std::min(m, glm::dot(planes[k].normalWorld, mid - planes[k].pointWorld) - radius);
    }
    return m;
  };
  // Brute force over the circle.
  float best = -1e9f;
  for (int k = 0; k < 36000; ++k) best = std::max(best, minSlack(MidAtSwivel(k * 0.01f * kDeg)));
  EXPECT_LT(best, 0.0f);
  EXPECT_GE(minSlack(s.midWorld), best - 1e-6f);
  ExpectVecNear(s.endWorld, p.endTargetWorld, 1e-5f);
}

TEST(LimbIkTest, ReversedStaysInFrontOfAnUpperPlane) {
  LimbIkProblem p = BaseProblem();
  p.gamma = 1.0f;
  p.midTargetWorld = {0, 0, 0.3f};
  const RelaxedPlane plane = MakePlane({0, 0, -1}, -0.15f, p.upperRadius);  // z <= 0.15
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  const LimbIkSolution s = Solve(p);
  // The mid target direction +Z is turned away from the plane normal until z = 0.15; the
  // azimuth is arbitrary (the target is straight along -n), so only z and |mid| are fixed.
  EXPECT_NEAR(s.midWorld.z, 0.15f, 1e-5f);
  EXPECT_NEAR(glm::length(s.midWorld), 0.3f, 1e-5f);
  EXPECT_TRUE(s.constraintsSatisfied);
}

TEST(LimbIkTest, ReversedProjectsAnOffCentreMidTargetOnTheCap) {
  LimbIkProblem p = BaseProblem();
  p.gamma = 1.0f;
  p.midTargetWorld = glm::vec3(0.6f, 0, 0.8f) * 0.3f;                       // (0.18, 0, 0.24)
  const RelaxedPlane plane = MakePlane({0, 0, -1}, -0.15f, p.upperRadius);  // z <= 0.15
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  const LimbIkSolution s = Solve(p);
  // Shortest move on the sphere: keep the azimuth (+X), z = 0.15, x = sqrt(0.09 - 0.0225).
  ExpectVecNear(s.midWorld, {std::sqrt(0.0675f), 0, 0.15f}, 1e-5f);
}

TEST(LimbIkTest, SwivelMovesContinuouslyWhileAPlaneIsActive) {
  // Slide the plane n = (0, 0.6, -0.8) from inactive to strongly active: the mid joint follows
  // the arc end without jumps.
  LimbIkProblem p = BaseProblem();
  RelaxedPlane plane;
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  glm::vec3 previous(0.0f);
  float maxStep = 0.0f;
  for (int k = 0; k <= 100; ++k) {
    const float bound = -0.2f + 0.0018f * k;  // from -0.2 (inactive) to -0.02
    plane = MakePlane({0, 0.6f, -0.8f}, bound, p.upperRadius);
    const LimbIkSolution s = Solve(p);
    EXPECT_TRUE(s.constraintsSatisfied) << bound;
    if (k > 0) maxStep = std::max(maxStep, glm::length(s.midWorld - previous));
    previous = s.midWorld;
  }
  // The whole sweep moves the mid by about R * 1.4 rad = 0.26 m over 100 steps.
  EXPECT_LT(maxStep, 0.01f);
  EXPECT_GT(glm::length(previous - glm::vec3(kCentre, 0, kCircleRadius)), 0.1f);
}

// ---- Choosing the swivel (docs/planes-and-ik.md "Choosing the swivel"): J = deepest violation
// + pull R (1 - cos swivel), pull = kIkSwivelPull, the best on each side of the preferred
// swivel, blended where their costs are within kIkSwivelTieBand R.
float SmoothstepOf(float lo, float hi, float x) {
  const float t = std::clamp((x - lo) / (hi - lo), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// An upper plane whose excluded arc is centred on the preferred swivel, turned by tau:
// n = (0, -sin tau, -cos tau) gives n . mid = -R cos(theta + tau) (u = +Z, v = -Y), so
// n . mid >= -0.1 excludes |theta + tau| < h = acos(0.1 / R) = 57.7 deg. Both ends -tau +- h are
// feasible, at J = pull R (1 - cos end). The nearer end alone jumped 2 R sin h = 0.317 m at
// tau = 0; the ends are now blended by a smoothstep of J- - J+ over [-band, band] along the
// chord (the preferred swivel itself at the exact tie), the nearer end exact outside the band.
float ExpectedTieSwivel(float tau) {
  const float h = std::acos(0.1f / kCircleRadius);
  const float plus = h - tau, minus = -h - tau;
  const float pull = kIkSwivelPull * kCircleRadius, band = kIkSwivelTieBand * kCircleRadius;
  const float w =
      SmoothstepOf(-band, band, pull * (1.0f - std::cos(minus)) - pull * (1.0f - std::cos(plus)));
  return std::atan2((1.0f - w) * std::sin(minus) + w * std::sin(plus),
                    (1.0f - w) * std::cos(minus) + w * std::cos(plus));
}

TEST(LimbIkTest, SwivelTieBetweenTwoArcEndsIsContinuous) {
  LimbIkProblem p = BaseProblem();
  RelaxedPlane plane;
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  const float h = std::acos(0.1f / kCircleRadius);
  EXPECT_NEAR(h, 57.7f * kDeg, 1e-3f);
  glm::vec3 previous(0.0f);
  float maxStep = 0.0f;
  for (int k = -300; k <= 300; ++k) {
    const float tau = 0.001f * k;
    plane = MakePlane({0, -std::sin(tau), -std::cos(tau)}, -0.1f, p.upperRadius);
    const LimbIkSolution s = Solve(p);
    EXPECT_NEAR(s.swivel, ExpectedTieSwivel(tau), 1e-4f) << tau;
    ExpectVecNear(s.midWorld, MidAtSwivel(s.swivel), 1e-5f);
    if (k > -300) maxStep = std::max(maxStep, glm::length(s.midWorld - previous));
    previous = s.midWorld;
  }
  // The blend sweeps 2 h over tau in about [-0.12, 0.12]: ~2.4 mm per 1e-3 rad step at most.
  EXPECT_LT(maxStep, 0.005f);
  // At the exact tie the preferred swivel; outside the band the nearer end, exactly feasible.
  plane = MakePlane({0, 0, -1}, -0.1f, p.upperRadius);
  EXPECT_NEAR(Solve(p).swivel, 0.0f, 1e-5f);
  for (float tau : {-0.3f, 0.3f}) {
    plane = MakePlane({0, -std::sin(tau), -std::cos(tau)}, -0.1f, p.upperRadius);
    const LimbIkSolution s = Solve(p);
    EXPECT_NEAR(s.swivel, tau > 0 ? h - tau : -h - tau, 1e-4f);
    EXPECT_NEAR(glm::dot(plane.normalWorld, s.midWorld - plane.pointWorld), p.upperRadius, 1e-5f);
    EXPECT_TRUE(s.constraintsSatisfied);
  }
}

// A lower plane almost along the root-end axis, short by 1 cm all around the circle:
// n = (nx, -k sin phi, k cos phi), k = 0.05, so slack(theta) = k R cos(theta - phi) - e with
// e = k R + 0.01. The max-min-slack swivel was its peak phi: the mid followed phi around the
// whole circle (2 R = 0.37 m at phi = pi) to gain at most 2 k R = 1.9 cm. Now
// J = -k R cos(theta - phi) + e + pull R (1 - cos theta) is least at
// theta = atan2(k sin phi, k cos phi + pull): within asin(k / pull) = 30 deg, continuous in phi.
TEST(LimbIkTest, InfeasiblePlaneTheSwivelBarelyMovesIsTradedContinuously) {
  LimbIkProblem p = BaseProblem();
  RelaxedPlane plane;
  p.lowerPlanes[0] = &plane;
  p.lowerPlaneCount = 1;
  const float k = 0.05f;
  const float nx = std::sqrt(1.0f - k * k);
  const float e = k * kCircleRadius + 0.01f;
  glm::vec3 previous(0.0f);
  float maxStep = 0.0f, maxSwivel = 0.0f;
  for (int i = 0; i <= 360; ++i) {
    const float phi = (i - 180) * kDeg;
    const glm::vec3 n(nx, -k * std::sin(phi), k * std::cos(phi));
    // n . mid >= e + n . centre; below n . end = 0.4 nx, so it is not loosened.
    plane = MakePlane(n, e + nx * kCentre, p.lowerRadius);
    const LimbIkSolution s = Solve(p);
    EXPECT_NEAR(s.swivel, std::atan2(k * std::sin(phi), k * std::cos(phi) + kIkSwivelPull), 1e-4f)
        << phi;
    EXPECT_FALSE(s.constraintsSatisfied);
    EXPECT_EQ(s.loosenedPlaneCount, 0);
    maxSwivel = std::max(maxSwivel, std::fabs(s.swivel));
    if (i > 0) maxStep = std::max(maxStep, glm::length(s.midWorld - previous));
    previous = s.midWorld;
  }
  EXPECT_LT(maxSwivel, std::asin(k / kIkSwivelPull) + 1e-4f);
  EXPECT_GT(maxSwivel, std::asin(k / kIkSwivelPull) - 1e-3f);
  EXPECT_LT(maxStep, 0.005f);  // 1 degree of phi turns the swivel by at most ~1 degree here
}

// The swivel window, traded against a plane's far arc end. The lower plane n . mid >= B with
// n = (c, -k sin tau, -k cos tau), c = 0.6, k = 0.8, tau = 0.2 and B = c a - k R cos(110 deg)
// (a the circle's centre) gives on the circle n . mid - B = k R (cos(110 deg) - cos(theta + tau)):
// it excludes |theta + tau| < 110 deg, and its nearer end, 98.5 deg, is beyond the kIkSwivelWindow
// of 90 deg (the window arc: R cos theta >= 0). The end satisfies it (n . end = 0.4 c = 0.24 >
// B = 0.19), so it is not loosened. The two are traded where their slacks cross,
// k (cos 110 - cos(theta + tau)) = cos theta, i.e. A cos theta + B' sin theta = k cos 110 with
// A = 1 + k cos tau, B' = -k sin tau: theta = atan2(B', A) + acos(k cos 110 / |(A, B')|)
// = 93.7 deg (k = 1 gives -tau / 2 + acos(cos 110 / (2 cos(tau / 2)))).
TEST(LimbIkTest, SwivelWindowIsTradedAgainstAFarArcEnd) {
  LimbIkProblem p = BaseProblem();
  const float tau = 0.2f, c = 0.6f, k = 0.8f;
  const float cos110 = std::cos(110.0f * kDeg);
  const glm::vec3 n(c, -k * std::sin(tau), -k * std::cos(tau));
  const float bound = c * kCentre - k * kCircleRadius * cos110;
  ASSERT_LT(bound, c * 0.4f);  // n . end > B: not loosened to the end
  const RelaxedPlane plane = MakePlane(n, bound, p.lowerRadius);
  p.lowerPlanes[0] = &plane;
  p.lowerPlaneCount = 1;
  const LimbIkSolution s = Solve(p);
  const float a = 1.0f + k * std::cos(tau), b = -k * std::sin(tau);
  const float expected = std::atan2(b, a) + std::acos(k * cos110 / std::hypot(a, b));
  EXPECT_GT(expected, 90.0f * kDeg);   // beyond the window
  EXPECT_LT(expected, 98.5f * kDeg);   // short of the plane's arc end
  EXPECT_NEAR(s.swivel, expected, 1e-4f);
  EXPECT_FALSE(s.constraintsSatisfied);
  ExpectVecNear(s.endWorld, p.endTargetWorld, 1e-5f);
  EXPECT_EQ(s.loosenedPlaneCount, 0);
  ExpectVecNear(s.midWorld, MidAtSwivel(s.swivel), 1e-5f);
}

// The bend hint: a mid target on the root-end axis gives no direction; the mid goes to the
// hint's side, centre + R hint. Halfway to kIkBendHintRatio R the two are added with the hint at
// weight (1 - 1/2)^3 = 1/8: target q = 0.125 R toward +Z, hint R / 8 toward -Y, so 45 degrees
// between them. From kIkBendHintRatio R on, the target alone (the preferred swivel of METHOD.md).
TEST(LimbIkTest, BendHintSetsTheSideOfAMidTargetOnTheAxis) {
  LimbIkProblem p = BaseProblem();
  p.bendHintWorld = {0, -1, 0};
  p.midTargetWorld = {0.2f, 0, 0};
  ExpectVecNear(Solve(p).midWorld, {kCentre, -kCircleRadius, 0}, 1e-5f);
  p.bendHintWorld = {0, 0, 0};  // no hint: the current mid's side (+Y), as before
  ExpectVecNear(Solve(p).midWorld, {kCentre, kCircleRadius, 0}, 1e-5f);
  p.bendHintWorld = {0, -1, 0};
  const float q = 0.5f * kIkBendHintRatio * kCircleRadius;
  EXPECT_NEAR(q, 0.125f * kCircleRadius, 1e-7f);
  p.midTargetWorld = {kCentre, 0, q};
  const float r = kCircleRadius * std::sqrt(0.5f);
  ExpectVecNear(Solve(p).midWorld, {kCentre, -r, r}, 1e-5f);
  p.midTargetWorld = {kCentre, 0, 1.01f * kIkBendHintRatio * kCircleRadius};
  ExpectVecNear(Solve(p).midWorld, {kCentre, 0, kCircleRadius}, 1e-5f);
}

TEST(LimbIkTest, DegenerateTargetsKeepTheCurrentDirections) {
  LimbIkProblem p = BaseProblem();
  p.endTargetWorld = p.rootWorld;  // no direction: the current end direction (0.25, 0.3, 0)
  const LimbIkSolution s = Solve(p);
  ExpectBoneLengths(p, s);
  ExpectVecNear(glm::normalize(s.endWorld - p.rootWorld), glm::normalize(p.endWorld), 1e-4f);
  p = BaseProblem();
  p.gamma = 1.0f;
  p.midTargetWorld = p.rootWorld;  // reversed with no direction: the current upper direction
  const LimbIkSolution r = Solve(p);
  ExpectVecNear(r.midWorld, p.midWorld, 1e-5f);
}

TEST(LimbIkTest, PlaneAlongTheAxisCannotBeFixedBySwivel) {
  // n = +X is the root-end axis: n . mid is the same all around the circle (0.234375).
  LimbIkProblem p = BaseProblem();
  // mid.x <= 0.2 holds at the root but nowhere on the circle (mid.x = 0.234375 for every swivel).
  const RelaxedPlane plane = MakePlane({-1, 0, 0}, -0.2f, p.upperRadius);
  p.upperPlanes[0] = &plane;
  p.upperPlaneCount = 1;
  RelaxedPlane rootSide = MakePlane({1, 0, 0}, -0.1f, p.upperRadius);  // satisfied everywhere
  p.upperPlanes[1] = &rootSide;
  p.upperPlaneCount = 2;
  p.midTargetWorld = {0.1f, 0.5f, 0.0f};
  const LimbIkSolution s = Solve(p);
  ExpectVecNear(s.midWorld, {kCentre, kCircleRadius, 0}, 1e-5f);  // preferred swivel kept
  EXPECT_FALSE(s.constraintsSatisfied);                           // honestly reported
  EXPECT_EQ(s.loosenedPlaneCount, 0);
}

// Applies x -> scale * rotation * x + translation (or a mirror) to a problem and its solution.
struct Similarity {
  glm::quat rotation{1, 0, 0, 0};
  glm::vec3 translation{0.0f};
  float scale = 1.0f;
  bool mirrorX = false;
  glm::vec3 Point(const glm::vec3& x) const { return scale * Direction(x) + translation; }
  glm::vec3 Direction(const glm::vec3& d) const {
    const glm::vec3 m = mirrorX ? glm::vec3(-d.x, d.y, d.z) : d;
    return rotation * m;
  }
  glm::quat Rotation(const glm::quat& q) const {
    // Mirror M R M of a rotation is the quaternion (w, x, -y, -z).
    const glm::quat m = mirrorX ? glm::quat(q.w, q.x, -q.y, -q.z) : q;
    return rotation * m;
  }
};

struct PlaneSet {
  RelaxedPlane planes[4];
};

LimbIkProblem GeneralProblem(PlaneSet* set) {
  LimbIkProblem p = BaseProblem();
  p.endTargetWorld = {0.35f, 0.12f, -0.05f};
  p.midTargetWorld = {0.15f, -0.1f, 0.3f};
  set->planes[0] = MakePlane({0.1f, 0.6f, -0.8f}, -0.1f, p.upperRadius);
  set->planes[1] = MakePlane({0.3f, -0.2f, -1.0f}, -0.2f, p.upperRadius);
  set->planes[2] = MakePlane({-0.2f, 0.9f, -0.3f}, -0.09f, p.lowerRadius);
  set->planes[3] = MakePlane({0.0f, 0.0f, 1.0f}, 0.5f, p.lowerRadius);  // violated at the end
  p.upperPlanes[0] = &set->planes[0];
  p.upperPlanes[1] = &set->planes[1];
  p.lowerPlanes[0] = &set->planes[2];
  p.lowerPlanes[1] = &set->planes[3];
  p.upperPlaneCount = 2;
  p.lowerPlaneCount = 2;
  p.gamma = 0.3f;
  return p;
}

void ExpectSolutionTransforms(const Similarity& t) {
  PlaneSet set;
  const LimbIkProblem p = GeneralProblem(&set);
  const LimbIkSolution s = Solve(p);
  PlaneSet movedSet = set;
  LimbIkProblem q = p;
  q.rootWorld = t.Point(p.rootWorld);
  q.midWorld = t.Point(p.midWorld);
  q.endWorld = t.Point(p.endWorld);
  q.midTargetWorld = t.Point(p.midTargetWorld);
  q.endTargetWorld = t.Point(p.endTargetWorld);
  q.upperRotationWorld = t.Rotation(p.upperRotationWorld);
  q.lowerRotationWorld = t.Rotation(p.lowerRotationWorld);
  q.endRotationWorld = t.Rotation(p.endRotationWorld);
  q.upperRadius *= t.scale;
  q.lowerRadius *= t.scale;
  for (int k = 0; k < 4; ++k) {
    movedSet.planes[k].pointWorld = t.Point(set.planes[k].pointWorld);
    movedSet.planes[k].normalWorld = t.Direction(set.planes[k].normalWorld);
  }
  q.upperPlanes[0] = &movedSet.planes[0];
  q.upperPlanes[1] = &movedSet.planes[1];
  q.lowerPlanes[0] = &movedSet.planes[2];
  q.lowerPlanes[1] = &movedSet.planes[3];
  const LimbIkSolution r = Solve(q);
  const float tolerance = 2e-5f * t.scale;
  ExpectVecNear(r.midWorld, t.Point(s.midWorld), tolerance);
  ExpectVecNear(r.endWorld, t.Point(s.endWorld), tolerance);
  ExpectQuatNear(r.upperRotationWorld, t.Rotation(s.upperRotationWorld), 1e-5f);
  ExpectQuatNear(r.lowerRotationWorld, t.Rotation(s.lowerRotationWorld), 1e-5f);
  ExpectQuatNear(r.endRotationWorld, t.Rotation(s.endRotationWorld), 1e-5f);
  EXPECT_NEAR(std::fabs(r.swivel), std::fabs(s.swivel), 1e-4f);
  EXPECT_EQ(r.constraintsSatisfied, s.constraintsSatisfied);
  EXPECT_EQ(r.loosenedPlaneCount, s.loosenedPlaneCount);
}

TEST(LimbIkTest, GeneralProblemIsConstrainedAndSatisfied) {
  PlaneSet set;
  const LimbIkProblem p = GeneralProblem(&set);
  const LimbIkSolution s = Solve(p);
  EXPECT_EQ(s.loosenedPlaneCount, 1);
  ExpectBoneLengths(p, s);
  LimbIkProblem standard = p;
  standard.gamma = 0.0f;
  const LimbIkSolution st = Solve(standard);
  EXPECT_GT(std::fabs(st.swivel), 0.01f);  // the planes moved the swivel
  EXPECT_TRUE(st.constraintsSatisfied);
}

TEST(LimbIkTest, InvariantUnderTranslationRotationAndUniformScale) {
  Similarity t;
  t.rotation = glm::angleAxis(1.1f, glm::normalize(glm::vec3(-1, 2, 0.5f)));
  t.translation = {2, -3, 0.5f};
  t.scale = 2.5f;
  ExpectSolutionTransforms(t);
  t.scale = 0.01f;  // a 5.5 mm limb, near the origin so float resolution is not the limit
  t.translation = {0.02f, -0.03f, 0.005f};
  ExpectSolutionTransforms(t);
}

TEST(LimbIkTest, MirroredProblemGivesTheMirroredSolution) {
  Similarity t;
  t.mirrorX = true;
  ExpectSolutionTransforms(t);
}

SurfaceCapsule MakeCapsule(const glm::vec3& start, const glm::vec3& end, float radius) {
  SurfaceCapsule c;
  c.startWorld = start;
  c.endWorld = end;
  c.radius = radius;
  c.length = glm::length(end - start);
  c.frameWorld = FrameFromAxes(end - start, glm::vec3(0, 0, 1));
  return c;
}

// Planes and IK together: the left forearm lies over the right one on the source; on the target
// the elbow is pulled down so that, without the planes, the forearm would cut through the right
// forearm. The relaxed plane ep_{leftLowerArm|rightLowerArm} keeps it above.
TEST(LimbIkTest, RelaxedPlanesKeepTheForearmOnItsSide) {
  PosedSurface surface{};
  for (int k = 0; k < kLimbSegmentCount; ++k) {  // the other limbs far away
    const glm::vec3 start(0.0f, 0.0f, 20.0f + 5.0f * k);
    surface.capsules[k] = MakeCapsule(start, start + glm::vec3(0, -0.3f, 0), 0.04f);
  }
  const int leftUpper = Index(LimbSegment::kLeftUpperArm);
  const int leftLower = Index(LimbSegment::kLeftLowerArm);
  const int rightLower = Index(LimbSegment::kRightLowerArm);
  surface.capsules[rightLower] = MakeCapsule({-0.2f, 0, 0.2f}, {0.2f, 0, 0.2f}, 0.04f);
  surface.capsules[leftUpper] = MakeCapsule({0.2f, 0.3f, 0}, {0.3f, 0.15f, 0.2f}, 0.05f);
  surface.capsules[leftLower] = MakeCapsule({0.3f, 0.15f, 0.2f}, {-0.1f, 0.15f, 0.2f}, 0.04f);
  EgocentricPlanes planes;
  RelaxedPlanes relaxed;
  ASSERT_OK((ComputeEgocentricPlanes{&surface, &planes}.Run()));
  ASSERT_OK((RelaxEgocentricPlanes{&surface, &planes, &relaxed}.Run()));
  // Source = target here: ep' is y = 0.04 + 0.035 (mid-gap), ep+ is y = 0.04 (j's tangent);
  // d' = (0.15 - 0.075 - 0.04) / 0.04 = 0.875, d+ = (0.15 - 0.04 - 0.04) / 0.04 = 1.75.
  const RelaxedPlane& plane =
      relaxed
          .relaxed[EgocentricPlaneIndex(LimbSegment::kLeftLowerArm, LimbSegment::kRightLowerArm)];
  const float kPrime = 1.0f / (1.0f + std::pow(2.0f, -0.875f));
  const float kPlus = 1.0f / (1.0f + std::pow(2.0f, -1.75f));
  const float sigma = kPrime / (kPrime + kPlus);
  EXPECT_NEAR(plane.sigma, sigma, 1e-5f);
  ExpectVecNear(plane.normalWorld, {0, 1, 0}, 1e-5f);
  const float planeY = sigma * 0.075f + (1.0f - sigma) * 0.04f;
  EXPECT_NEAR(plane.pointWorld.y, planeY, 1e-5f);

  LimbIkProblem p;
  p.rootWorld = surface.capsules[leftUpper].startWorld;
  p.midWorld = surface.capsules[leftUpper].endWorld;
  p.endWorld = surface.capsules[leftLower].endWorld;
  p.upperRotationWorld = surface.capsules[leftUpper].frameWorld;
  p.lowerRotationWorld = surface.capsules[leftLower].frameWorld;
  p.endRotationWorld = p.lowerRotationWorld;
  p.endTargetWorld = {-0.1f, 0.1f, 0.3f};
  p.midTargetWorld = {0.2f, -0.4f, 0.1f};  // pulls the elbow down, under the right forearm
  p.upperRadius = 0.05f;
  p.lowerRadius = 0.04f;
  const SurfaceCapsule& other = surface.capsules[rightLower];
  const LimbIkSolution free = Solve(p);
  EXPECT_LT(CapsuleCapsuleSignedDistance(free.midWorld, free.endWorld, p.lowerRadius,
                                         other.startWorld, other.endWorld, other.radius),
            -0.005f);

  PlanesConstrainingSegment(relaxed, LimbSegment::kLeftUpperArm, p.upperPlanes);
  PlanesConstrainingSegment(relaxed, LimbSegment::kLeftLowerArm, p.lowerPlanes);
  p.upperPlaneCount = kPlanesPerSegment;
  p.lowerPlaneCount = kPlanesPerSegment;
  const LimbIkSolution constrained = Solve(p);
  EXPECT_TRUE(constrained.constraintsSatisfied);
  ExpectVecNear(constrained.endWorld, p.endTargetWorld, 1e-5f);
  EXPECT_NEAR(constrained.midWorld.y, planeY + p.lowerRadius, 1e-5f);  // on the arc's end
  EXPECT_GT(CapsuleCapsuleSignedDistance(constrained.midWorld, constrained.endWorld, p.lowerRadius,
                                         other.startWorld, other.endWorld, other.radius),
            0.01f);
}

// ---- Validate: one test per bad field.

void ExpectInvalid(const LimbIkProblem& p, const char* fragment) {
  LimbIkSolution s;
  const Status status = SolveLimbIk{&p, &s}.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find(fragment), std::string::npos) << status.message();
}

TEST(LimbIkValidateTest, NullProblemAndOutput) {
  const Status s = SolveLimbIk{}.Validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("problem is null"), std::string::npos);
  EXPECT_NE(s.message().find("output is null"), std::string::npos);
}

TEST(LimbIkValidateTest, NonFiniteRoot) {
  LimbIkProblem p = BaseProblem();
  p.rootWorld.y = std::nanf("");
  ExpectInvalid(p, "rootWorld is not finite");
}

TEST(LimbIkValidateTest, NonFiniteMid) {
  LimbIkProblem p = BaseProblem();
  p.midWorld.x = INFINITY;
  ExpectInvalid(p, "midWorld is not finite");
}

TEST(LimbIkValidateTest, NonFiniteEnd) {
  LimbIkProblem p = BaseProblem();
  p.endWorld.z = std::nanf("");
  ExpectInvalid(p, "endWorld is not finite");
}

TEST(LimbIkValidateTest, NonFiniteMidTarget) {
  LimbIkProblem p = BaseProblem();
  p.midTargetWorld.z = -INFINITY;
  ExpectInvalid(p, "midTargetWorld is not finite");
}

TEST(LimbIkValidateTest, NonFiniteEndTarget) {
  LimbIkProblem p = BaseProblem();
  p.endTargetWorld.x = std::nanf("");
  ExpectInvalid(p, "endTargetWorld is not finite");
}

TEST(LimbIkValidateTest, NonFiniteBendHint) {
  LimbIkProblem p = BaseProblem();
  p.bendHintWorld.y = std::nanf("");
  ExpectInvalid(p, "bendHintWorld is not finite");
}

TEST(LimbIkValidateTest, BadUpperRotation) {
  LimbIkProblem p = BaseProblem();
  p.upperRotationWorld = glm::quat(0, 0, 0, 0);
  ExpectInvalid(p, "upperRotationWorld");
}

TEST(LimbIkValidateTest, BadLowerRotation) {
  LimbIkProblem p = BaseProblem();
  p.lowerRotationWorld.w = std::nanf("");
  ExpectInvalid(p, "lowerRotationWorld");
}

TEST(LimbIkValidateTest, BadEndRotation) {
  LimbIkProblem p = BaseProblem();
  p.endRotationWorld = glm::quat(2, 0, 0, 0);
  ExpectInvalid(p, "endRotationWorld");
}

TEST(LimbIkValidateTest, BadEndTargetRotationOnlyWhenUsed) {
  LimbIkProblem p = BaseProblem();
  p.endTargetRotationWorld = glm::quat(0, 0, 0, 0);
  LimbIkSolution s;
  EXPECT_OK((SolveLimbIk{&p, &s}.Run()));
  p.hasEndTargetRotation = true;
  ExpectInvalid(p, "endTargetRotationWorld");
}

TEST(LimbIkValidateTest, GammaOutsideUnitInterval) {
  LimbIkProblem p = BaseProblem();
  p.gamma = 1.5f;
  ExpectInvalid(p, "gamma");
  p.gamma = -0.01f;
  ExpectInvalid(p, "gamma");
  p.gamma = std::nanf("");
  ExpectInvalid(p, "gamma");
}

TEST(LimbIkValidateTest, ZeroLengthBone) {
  LimbIkProblem p = BaseProblem();
  p.midWorld = p.rootWorld;
  ExpectInvalid(p, "ZeroLengthBone: the upper bone");
  p = BaseProblem();
  p.endWorld = p.midWorld;
  ExpectInvalid(p, "ZeroLengthBone: the lower bone");
}

TEST(LimbIkValidateTest, NegativeRadius) {
  LimbIkProblem p = BaseProblem();
  p.upperRadius = -0.1f;
  ExpectInvalid(p, "upperRadius");
  p = BaseProblem();
  p.lowerRadius = std::nanf("");
  ExpectInvalid(p, "lowerRadius");
}

TEST(LimbIkValidateTest, PlaneCountOutOfRange) {
  LimbIkProblem p = BaseProblem();
  p.upperPlaneCount = 7;
  ExpectInvalid(p, "upperPlanes count 7");
  p = BaseProblem();
  p.lowerPlaneCount = -1;
  ExpectInvalid(p, "lowerPlanes count -1");
}

TEST(LimbIkValidateTest, NullPlane) {
  LimbIkProblem p = BaseProblem();
  p.lowerPlaneCount = 1;
  ExpectInvalid(p, "lowerPlanes[0] is null");
}

TEST(LimbIkValidateTest, BadPlane) {
  LimbIkProblem p = BaseProblem();
  RelaxedPlane nonUnit;
  nonUnit.normalWorld = {0, 2, 0};
  p.upperPlanes[0] = &nonUnit;
  p.upperPlaneCount = 1;
  ExpectInvalid(p, "upperPlanes[0] has a non-unit normal");
  RelaxedPlane nan;
  nan.pointWorld.x = std::nanf("");
  p.upperPlanes[0] = &nan;
  ExpectInvalid(p, "upperPlanes[0] is not finite");
}

}  // namespace
}  // namespace egomap

namespace egomap {
namespace {

// The preference bound (limb_ik.h midPreferenceBound) on the base problem's circle: the mid at
// swivel theta is (a, -R sin(theta), R cos(theta)), so with n = -Y, n . mid = R sin(theta); its
// peak is at phi = pi / 2 (slack a cos + b sin - e with a = 0, b = R). For a bound B > 0 the
// preference turns by phi * share, share = min(1, B / (R (1 - cos phi) + 0.1 R)) = B / (1.1 R).
LimbIkProblem PreferenceProblem(float bound) {
  LimbIkProblem p = BaseProblem();
  p.hasMidPreferenceBound = true;
  p.midPreferenceNormal = {0, -1, 0};
  p.midPreferenceBound = bound;
  return p;
}

TEST(LimbIkTest, MidPreferenceBoundTurnsThePreferredSwivel) {
  const LimbIkSolution s = Solve(PreferenceProblem(0.05f));
  const float turn = 0.5f * 3.14159265f * std::min(1.0f, 0.05f / (1.1f * kCircleRadius));
  ExpectVecNear(s.midWorld, MidAtSwivel(turn), 1e-5f);
  EXPECT_GE(-s.midWorld.y, 0.05f);     // over-met where |phi| <= pi / 2 (cos is concave there)
  EXPECT_NEAR(s.swivel, 0.0f, 1e-6f);  // no plane: the turned preference itself
  ExpectVecNear(s.endWorld, BaseProblem().endTargetWorld, 1e-5f);
}

TEST(LimbIkTest, MidPreferenceBoundAlreadyMetChangesNothing) {
  const LimbIkSolution s = Solve(PreferenceProblem(-0.01f));
  ExpectVecNear(s.midWorld, MidAtSwivel(0.0f), 1e-5f);
}

// TargetOutOfReach for the bound: beyond the circle (B > R) the preference goes to the peak.
TEST(LimbIkTest, MidPreferenceBoundOutOfReachGoesToThePeak) {
  const LimbIkSolution s = Solve(PreferenceProblem(0.3f));
  ExpectVecNear(s.midWorld, MidAtSwivel(0.5f * 3.14159265f), 1e-5f);
}

// Lipschitz in the bound, also where the preferred swivel is near the peak (phi = 0.05 here),
// where an exact arc end (or share without the 0.1 R) has a gain of ~2 / phi = 40.
TEST(LimbIkTest, MidPreferenceBoundIsLipschitzInTheBound) {
  for (const float phi : {0.05f, 0.5f, 1.5f}) {
    // n at swivel phi from u = +Z toward v = -Y.
    const glm::vec3 n(0, -std::sin(phi), std::cos(phi));
    float worst = 0.0f;
    glm::vec3 previous(0.0f);
    const float step = 1e-4f;
    for (int k = 0; k <= 4000; ++k) {
      LimbIkProblem p = PreferenceProblem(0.0f);
      p.midPreferenceNormal = n;
      p.midPreferenceBound = -0.1f + k * step;
      const glm::vec3 mid = Solve(p).midWorld;
      if (k > 0) worst = std::max(worst, glm::length(mid - previous) / step);
      previous = mid;
    }
    // 1 / sqrt(2 * 0.1) = 2.24 over R, times R on the circle, plus float noise.
    EXPECT_LT(worst, 2.5f) << "phi " << phi;
  }
}

TEST(LimbIkValidateTest, BadMidPreferenceBound) {
  LimbIkProblem p = PreferenceProblem(0.05f);
  p.midPreferenceNormal = {0, 2, 0};
  ExpectInvalid(p, "midPreferenceBound is not finite or has a non-unit normal");
  p.midPreferenceNormal = {0, 1, 0};
  p.midPreferenceBound = std::nanf("");
  ExpectInvalid(p, "midPreferenceBound is not finite or has a non-unit normal");
  p.hasMidPreferenceBound = false;  // ignored when off
  LimbIkSolution s;
  EXPECT_TRUE((SolveLimbIk{&p, &s}.Run()).ok());
}

}  // namespace
}  // namespace egomap
