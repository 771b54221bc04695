// Arm pair refinement (arm_pair.h, docs/choices.md "Arm pair refinement"): each constraint's
// first round against hand-computed corrections, invariants (nothing violated: nothing moves; the
// mirrored pair gives the mirrored result; bone lengths kept), continuity, and every bad field.
#include "engine/arm_pair.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/geometry.h"
#include "test_util.h"

namespace egomap {
namespace {

void ExpectVecNear(const glm::vec3& a, const glm::vec3& b, float tolerance) {
  EXPECT_NEAR(a.x, b.x, tolerance);
  EXPECT_NEAR(a.y, b.y, tolerance);
  EXPECT_NEAR(a.z, b.z, tolerance);
}

void SetCapsule(PosedSurface* s, LimbSegment segment, const glm::vec3& a, const glm::vec3& b,
                float radius) {
  SurfaceCapsule& c = s->capsules[Index(segment)];
  c.startWorld = a;
  c.endWorld = b;
  c.radius = radius;
  c.length = glm::length(b - a);
  c.frameWorld = glm::quat(1, 0, 0, 0);
}

// The arms' capsules of `s` from two chains (radius 0.04 everywhere); the legs far below.
PosedSurface SurfaceOf(const std::array<ArmChain, 2>& arms) {
  PosedSurface s{};
  const LimbSegment upper[2] = {LimbSegment::kLeftUpperArm, LimbSegment::kRightUpperArm};
  const LimbSegment lower[2] = {LimbSegment::kLeftLowerArm, LimbSegment::kRightLowerArm};
  for (int a = 0; a < 2; ++a) {
    SetCapsule(&s, upper[a], arms[a].shoulderWorld, arms[a].elbowWorld, 0.04f);
    SetCapsule(&s, lower[a], arms[a].elbowWorld, arms[a].handWorld, 0.04f);
  }
  for (LimbSegment leg : {LimbSegment::kLeftUpperLeg, LimbSegment::kLeftLowerLeg,
                          LimbSegment::kRightUpperLeg, LimbSegment::kRightLowerLeg})
    SetCapsule(&s, leg, {0, -5, 0}, {0, -6, 0}, 0.05f);
  return s;
}

// Forearms crossing in front of the chest (forward +Z): the left from its elbow (0.15, 0, 0.1) to
// its hand (-0.1, 0, 0.25), the right from (-0.15, dy, 0.1) to (0.1, dy, 0.25). They cross at
// s = t = 0.6 (x = 0, z = 0.19), dy apart vertically. Shoulders (+-0.2, 0.3, 0).
std::array<ArmChain, 2> CrossedArms(float dy) {
  std::array<ArmChain, 2> arms;
  arms[0] = {{0.2f, 0.3f, 0}, {0.15f, 0, 0.1f}, {-0.1f, 0, 0.25f}};
  arms[1] = {{-0.2f, 0.3f + dy, 0}, {-0.15f, dy, 0.1f}, {0.1f, dy, 0.25f}};
  return arms;
}

RefineArmPair Stage(const std::array<ArmChain, 2>& arms, const PosedSurface* source) {
  RefineArmPair r;
  r.arms = arms;
  r.upperRadius = {0.04f, 0.04f};
  r.lowerRadius = {0.04f, 0.04f};
  r.sourceSurface = source;
  r.heightRatio = 1.0f;
  r.sourceHeight = 1.0f;
  return r;
}

std::array<ArmChain, 2> RunStage(RefineArmPair r) {
  std::array<ArmChain, 2> out;
  r.output = &out;
  const Status status = r.Run();
  EXPECT_TRUE(status.ok()) << status.message();
  return out;
}

void ExpectBoneLengthsKept(const std::array<ArmChain, 2>& in, const std::array<ArmChain, 2>& out) {
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(out[a].shoulderWorld, in[a].shoulderWorld);
    EXPECT_NEAR(glm::length(out[a].elbowWorld - out[a].shoulderWorld),
                glm::length(in[a].elbowWorld - in[a].shoulderWorld), 1e-6f);
    EXPECT_NEAR(glm::length(out[a].handWorld - out[a].elbowWorld),
                glm::length(in[a].handWorld - in[a].elbowWorld), 1e-6f);
  }
}

TEST(ArmPair, NothingViolatedLeavesTheArmsExactly) {
  const std::array<ArmChain, 2> arms = CrossedArms(0.2f);  // 0.2 apart: no contact
  const PosedSurface source = SurfaceOf(arms);
  const std::array<ArmChain, 2> out = RunStage(Stage(arms, &source));
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(out[a].elbowWorld, arms[a].elbowWorld);
    EXPECT_EQ(out[a].handWorld, arms[a].handWorld);
  }
}

// The forearms 0.03 apart with radii 0.04 (depth 0.05) where the source's were apart (allowed 0):
// each side moves 0.025 along the line of the closest points, n = (0, -1, 0) for the left. At
// t = 0.6 the hand takes 0.6 / (0.4^2 + 0.6^2) of it, the elbow 0.4 / 0.52; the hand ends there
// (it is reachable), the elbow on its circle.
TEST(ArmPair, ForearmsInEachOtherArePushedApart) {
  const std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  const PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  RefineArmPair r = Stage(arms, &source);
  r.rounds = 1;
  const std::array<ArmChain, 2> out = RunStage(r);
  const float handShare = 0.6f / 0.52f;
  ExpectVecNear(out[0].handWorld, arms[0].handWorld + handShare * glm::vec3(0, -0.025f, 0), 1e-6f);
  ExpectVecNear(out[1].handWorld, arms[1].handWorld + handShare * glm::vec3(0, 0.025f, 0), 1e-6f);
  ExpectBoneLengthsKept(arms, out);
  // More rounds: down to the allowed depth (0).
  r.rounds = 16;
  const std::array<ArmChain, 2> converged = RunStage(r);
  EXPECT_LT(CapsulePenetrationDepth(converged[0].elbowWorld, converged[0].handWorld, 0.04f,
                                    converged[1].elbowWorld, converged[1].handWorld, 0.04f),
            1e-3f);
  ExpectBoneLengthsKept(arms, converged);
}

// The source forearms already overlap by 0.05 (the same pose): the target may as well, scaled by
// the height ratio (1 here: nothing moves; 0.5: half of it must go).
TEST(ArmPair, SourceDepthIsAllowedScaled) {
  const std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  const PosedSurface source = SurfaceOf(arms);
  const std::array<ArmChain, 2> same = RunStage(Stage(arms, &source));
  EXPECT_EQ(same[0].handWorld, arms[0].handWorld);
  RefineArmPair r = Stage(arms, &source);
  r.heightRatio = 0.5f;  // allowed 0.025 of the 0.05
  r.rounds = 1;
  const std::array<ArmChain, 2> out = RunStage(r);
  ExpectVecNear(out[0].handWorld, arms[0].handWorld + (0.6f / 0.52f) * glm::vec3(0, -0.0125f, 0),
                1e-6f);
}

// The left hand 0.1 from the right upper arm's axis (x = -0.2, z = 0), anchored at 0.08 with
// weight 1: it moves 0.02 toward the axis, its elbow follows on its circle.
TEST(ArmPair, HandAnchoredOnTheOtherArmKeepsItsAxisDistance) {
  std::array<ArmChain, 2> arms;
  arms[0] = {{0.2f, 0.3f, 0}, {0.05f, 0.1f, 0.15f}, {-0.1f, 0.15f, 0}};
  arms[1] = {{-0.2f, 0.3f, 0}, {-0.2f, 0, 0}, {-0.2f, -0.25f, 0}};
  const PosedSurface source = SurfaceOf(arms);
  RefineArmPair r = Stage(arms, &source);
  r.upperRadius = {0.03f, 0.03f};
  r.lowerRadius = {0.03f, 0.03f};
  r.handAnchors[0].weight = 1.0f;
  r.handAnchors[0].segment = LimbSegment::kRightUpperArm;
  r.handAnchors[0].axisDistance = 0.08f;
  r.handAnchors[1].segment = LimbSegment::kLeftUpperArm;
  r.rounds = 1;
  const std::array<ArmChain, 2> out = RunStage(r);
  ExpectVecNear(out[0].handWorld, {-0.12f, 0.15f, 0}, 1e-6f);
  EXPECT_EQ(out[1].handWorld, arms[1].handWorld);
  ExpectBoneLengthsKept(arms, out);
  // Half the weight, half the move.
  r.handAnchors[0].weight = 0.5f;
  ExpectVecNear(RunStage(r)[0].handWorld, {-0.11f, 0.15f, 0}, 1e-6f);
}

// The trunk clearance's half-space x >= 0.05 on the left elbow (l1 = l2 = 0.3, hand 0.5 below the
// shoulder: circle of radius sqrt(0.09 - 0.0625) at y = -0.25): the wanted elbow (0.05, -0.25,
// R) projects onto the circle at R (0.05, 0, R) / |(0.05, 0, R)|; the hand does not move.
TEST(ArmPair, ElbowIsPushedOntoItsTrunkClearance) {
  const float radius = std::sqrt(0.09f - 0.0625f);
  std::array<ArmChain, 2> arms;
  arms[0] = {{0, 0, 0}, {0, -0.25f, radius}, {0, -0.5f, 0}};
  arms[1] = {{-1, 0, 0}, {-1, -0.3f, 0}, {-1, -0.55f, 0}};
  const PosedSurface source = SurfaceOf(arms);
  TrunkClearances clearances;
  clearances.arms[0].active = true;
  clearances.arms[0].normalWorld = {1, 0, 0};
  clearances.arms[0].elbowBound = 0.05f;
  RefineArmPair r = Stage(arms, &source);
  r.clearances = &clearances;
  r.rounds = 1;
  const std::array<ArmChain, 2> out = RunStage(r);
  const glm::vec3 direction = glm::normalize(glm::vec3(0.05f, 0, radius));
  ExpectVecNear(out[0].elbowWorld, glm::vec3(0, -0.25f, 0) + radius * direction, 1e-6f);
  ExpectVecNear(out[0].handWorld, arms[0].handWorld, 1e-6f);
  EXPECT_EQ(out[1].elbowWorld, arms[1].elbowWorld);
  // An inactive clearance does nothing.
  clearances.arms[0].active = false;
  EXPECT_EQ(RunStage(r)[0].elbowWorld, arms[0].elbowWorld);
}

// An arm hanging nearly straight (as at rest: the elbow 0.2 mm off the shoulder-hand line, the
// hand within the reach clamp's 1e-6 of the reach) whose elbow a bound met with equality pushes by
// float noise (1e-7): it moves by about that much. Placing it afresh would bend it, since the clamp
// puts the elbow sqrt(0.25^2 - (0.25 - 1.7e-7)^2 + 4e-8) = 0.35 mm off the line (measured as a
// 2.4e-5 m source = target deviation before the placement became a move).
TEST(ArmPair, AStraightArmMovesByAVanishingCorrectionOnly) {
  constexpr float kOffLine = 2e-4f;
  std::array<ArmChain, 2> arms;
  arms[0] = {{0, 0, 0}, {0, -0.25f, kOffLine}, {0, -0.5f, 0}};
  arms[1] = {{-1, 0, 0}, {-1, -0.25f, 0}, {-1, -0.55f, 0}};
  const PosedSurface source = SurfaceOf(arms);
  TrunkClearances clearances;
  clearances.arms[0].active = true;
  clearances.arms[0].normalWorld = {1, 0, 0};
  clearances.arms[0].elbowBound = 1e-7f;
  RefineArmPair r = Stage(arms, &source);
  r.clearances = &clearances;
  r.rounds = 1;
  const std::array<ArmChain, 2> out = RunStage(r);
  EXPECT_LT(glm::length(out[0].elbowWorld - arms[0].elbowWorld), 1e-6f);
  EXPECT_LT(glm::length(out[0].handWorld - arms[0].handWorld), 1e-6f);
  EXPECT_EQ(out[1].elbowWorld, arms[1].elbowWorld);
}

// Forearms crossing as an X seen from the front (they meet at x = 0, y = 0.01): the source's left
// one 0.09 in front of the right (+Z), 0.01 apart with radii 0.04 (the order counts fully); the
// target's 0.09 behind, not touching: after the rounds the order is the source's.
TEST(ArmPair, CrossedForearmsKeepTheSourceOrder) {
  auto arms = [](float leftZ) {
    std::array<ArmChain, 2> a;
    a[0] = {{0.2f, 0.3f, 0}, {0.15f, -0.05f, 0.1f + leftZ}, {-0.1f, 0.05f, 0.1f + leftZ}};
    a[1] = {{-0.2f, 0.3f, 0}, {-0.15f, -0.05f, 0.1f}, {0.1f, 0.05f, 0.1f}};
    return a;
  };
  std::array<ArmChain, 2> sourceArms = arms(0.09f);
  PosedSurface source = SurfaceOf(sourceArms);
  const std::array<ArmChain, 2> target = arms(-0.09f);
  RefineArmPair r = Stage(target, &source);
  r.upperRadius = {0.01f, 0.01f};  // thin target arms: no penetration, only the order
  r.lowerRadius = {0.01f, 0.01f};
  const float orderBefore = -0.09f;
  const std::array<ArmChain, 2> out = RunStage(r);
  const SegmentPair p = ClosestPointsBetweenSegments(out[0].elbowWorld, out[0].handWorld,
                                                     out[1].elbowWorld, out[1].handWorld);
  EXPECT_LT(orderBefore, 0.0f);
  EXPECT_GT(p.pointFirst.z - p.pointSecond.z, 0.0f);
  ExpectBoneLengthsKept(target, out);
}

glm::vec3 Mirror(const glm::vec3& v) { return {-v.x, v.y, v.z}; }

TEST(ArmPair, MirroredPairGivesTheMirroredResult) {
  std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  arms[0].handWorld += glm::vec3(0.01f, 0.02f, -0.01f);  // not symmetric by itself
  const PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  std::array<ArmChain, 2> mirrored;
  std::array<ArmChain, 2> mirroredSourceArms;
  const std::array<ArmChain, 2> sourceArms = CrossedArms(0.3f);
  for (int a = 0; a < 2; ++a) {
    mirrored[1 - a] = {Mirror(arms[a].shoulderWorld), Mirror(arms[a].elbowWorld),
                       Mirror(arms[a].handWorld)};
    mirroredSourceArms[1 - a] = {Mirror(sourceArms[a].shoulderWorld),
                                 Mirror(sourceArms[a].elbowWorld), Mirror(sourceArms[a].handWorld)};
  }
  const PosedSurface mirroredSource = SurfaceOf(mirroredSourceArms);
  const std::array<ArmChain, 2> out = RunStage(Stage(arms, &source));
  const std::array<ArmChain, 2> outMirrored = RunStage(Stage(mirrored, &mirroredSource));
  EXPECT_GT(glm::length(out[0].handWorld - arms[0].handWorld), 1e-3f);  // it did move
  for (int a = 0; a < 2; ++a) {
    ExpectVecNear(outMirrored[1 - a].elbowWorld, Mirror(out[a].elbowWorld), 1e-6f);
    ExpectVecNear(outMirrored[1 - a].handWorld, Mirror(out[a].handWorld), 1e-6f);
  }
}

// As the forearms come together and into each other (0.12 apart to touching through), the
// refined hands move continuously: no step larger than 3 times the input's.
TEST(ArmPair, ContinuousAsTheForearmsMeet) {
  const PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  const float step = 5e-4f;
  glm::vec3 previous[2] = {glm::vec3(0.0f), glm::vec3(0.0f)};
  float worst = 0.0f;
  for (int k = 0; k <= 220; ++k) {
    const float dy = 0.12f - k * step;
    const std::array<ArmChain, 2> out = RunStage(Stage(CrossedArms(dy), &source));
    for (int a = 0; a < 2; ++a) {
      // The right arm's input moves by `step` each time; compare the outputs' moves to it.
      if (k > 0) worst = std::max(worst, glm::length(out[a].handWorld - previous[a]) / step);
      previous[a] = out[a].handWorld;
    }
  }
  EXPECT_LT(worst, 3.0f);
}

// Hands that touch each other (docs/choices.md "Hands that touch each other"): two hands whose
// skin is a sphere of radius 0.05 around the wrist (the 26 support points at 0.05 along their
// directions, so the extent along +-x is exactly 0.05), reaching in front of the chest on the
// x axis. The left arm's hand at (x, 0, 0.3), the right's at (-x, 0, 0.3).
EffectorShape SphereHand() {
  EffectorShape shape;
  for (int k = 0; k < kEffectorDirectionCount; ++k)
    shape.pointCanonical[k] = 0.05f * EffectorDirection(k);
  shape.calibrated = true;
  return shape;
}

std::array<ArmChain, 2> ReachingArms(float x) {
  std::array<ArmChain, 2> arms;
  arms[0] = {{0.2f, 0.3f, 0}, {0.25f, 0, 0.1f}, {x, 0, 0.3f}};
  arms[1] = {{-0.2f, 0.3f, 0}, {-0.25f, 0, 0.1f}, {-x, 0, 0.3f}};
  return arms;
}

RefineArmPair HandsStage(const std::array<ArmChain, 2>& arms, float sourceX,
                         const EffectorShape* shape, PosedSurface* source) {
  *source = SurfaceOf(ReachingArms(sourceX));
  // Thin source forearms, apart (the pair counts only where the forearms do not touch too).
  for (LimbSegment s : {LimbSegment::kLeftLowerArm, LimbSegment::kRightLowerArm})
    source->capsules[Index(s)].radius = 0.01f;
  RefineArmPair r = Stage(arms, source);
  r.sourceHeight = 1.0f;
  for (int a = 0; a < 2; ++a) {
    r.hands.sourceShape[a] = shape;
    r.hands.targetShape[a] = shape;
  }
  r.hands.sourceHandWorld = {glm::vec3(sourceX, 0, 0.3f), glm::vec3(-sourceX, 0, 0.3f)};
  return r;
}

// A trunk/head mesh whose every triangle is (a, b, c).
PosedSurface PlaneTrunk(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  PosedSurface s{};
  for (SurfaceTriangle& t : s.triangles) {
    t.aWorld = a;
    t.bWorld = b;
    t.cWorld = c;
  }
  return s;
}

// Source hands touching (wrists 0.1 apart: gap 0); the target's 0.14 apart (gap 0.04, beyond the
// dead band of 0.002 by 0.038): each hand moves 0.019 toward the other in the first round, which
// leaves the gap at the band, so the second round does nothing.
TEST(ArmPair, HandsThatTouchOnTheSourceComeTogether) {
  const EffectorShape shape = SphereHand();
  PosedSurface source;
  const std::array<ArmChain, 2> arms = ReachingArms(0.07f);
  const std::array<ArmChain, 2> out = RunStage(HandsStage(arms, 0.05f, &shape, &source));
  ExpectVecNear(out[0].handWorld, glm::vec3(0.051f, 0, 0.3f), 1e-6f);
  ExpectVecNear(out[1].handWorld, glm::vec3(-0.051f, 0, 0.3f), 1e-6f);
  ExpectBoneLengthsKept(arms, out);
  // Scaled by the height ratio: the source gap 0.002 (wrists 0.102 apart) at ratio 2 wants 0.004,
  // the band 0.002 of the target's height 1: each hand moves (0.04 - 0.004 - 0.002) / 2 = 0.017.
  RefineArmPair scaled = HandsStage(arms, 0.051f, &shape, &source);
  scaled.heightRatio = 2.0f;
  scaled.sourceHeight = 0.5f;
  const std::array<ArmChain, 2> outScaled = RunStage(scaled);
  ExpectVecNear(outScaled[0].handWorld, glm::vec3(0.053f, 0, 0.3f), 1e-6f);
}

// One-sided, and only where the source hands touch: hands nearer than the source's gap stay (not
// pushed apart), and so do hands whose source hands are 0.08 apart (beyond handsNoGap, 0.04 of
// the source height), or when the pair is off.
TEST(ArmPair, HandsAreNotPushedApartNorPulledWhereTheSourceHandsAreApart) {
  const EffectorShape shape = SphereHand();
  PosedSurface source;
  const std::array<ArmChain, 2> near = ReachingArms(0.04f);  // gap -0.02
  const std::array<ArmChain, 2> outNear = RunStage(HandsStage(near, 0.05f, &shape, &source));
  const std::array<ArmChain, 2> far = ReachingArms(0.07f);
  const std::array<ArmChain, 2> outApart = RunStage(HandsStage(far, 0.09f, &shape, &source));
  RefineArmPair off = HandsStage(far, 0.05f, &shape, &source);
  off.handPair = false;
  const std::array<ArmChain, 2> outOff = RunStage(off);
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(outNear[a].handWorld, near[a].handWorld);
    EXPECT_EQ(outApart[a].handWorld, far[a].handWorld);
    EXPECT_EQ(outOff[a].handWorld, far[a].handWorld);
  }
  // Halfway through the fade (source gap 0.0225 of the height: weight 1/2): the gap 0.04 wants
  // 0.0225, each hand moves 0.5 * 0.5 * (0.04 - 0.0225 - 0.002) = 0.003875 in the first round and
  // 0.5 * 0.5 * (0.03225 - 0.0245) = 0.0019375 in the second.
  const std::array<ArmChain, 2> outHalf =
      RunStage(HandsStage(far, 0.05f + 0.5f * 0.0225f, &shape, &source));
  EXPECT_NEAR(0.07f - outHalf[0].handWorld.x, 0.003875f + 0.0019375f, 1e-6f);
}

// The left hand is anchored on a plane it may not go into (x = 0.04, outward +x, the hand 0.03
// off it): its share of the move is taken out entirely, so it stays, and the right hand comes
// the rest of the way: 0.019 in the first round, (0.121 - 0.1 - 0.002) / 2 = 0.0095 in the
// second, ending at x = -0.0415.
TEST(ArmPair, AnAnchoredHandSlidesOverItsElementNotIntoIt) {
  const EffectorShape shape = SphereHand();
  PosedSurface source;
  const std::array<ArmChain, 2> arms = ReachingArms(0.07f);
  RefineArmPair r = HandsStage(arms, 0.05f, &shape, &source);
  const PosedSurface trunk = PlaneTrunk({0.04f, -1, -1}, {0.04f, 1, -1}, {0.04f, 0, 2});
  r.hands.trunkSurface = &trunk;
  HandAnchorOnElement& plane = r.hands.anchors[0];
  plane.known = true;
  plane.distance = 0.03f;
  const std::array<ArmChain, 2> out = RunStage(r);
  ExpectVecNear(out[0].handWorld, arms[0].handWorld, 1e-6f);
  ExpectVecNear(out[1].handWorld, glm::vec3(-0.0415f, 0, 0.3f), 1e-6f);
  // Its target 0.02 off the plane but the IK's hand 0.03: it is not brought nearer than the IK
  // had it (the pair only undoes its own lifting).
  r.hands.anchors[0].distance = 0.02f;
  const std::array<ArmChain, 2> outHeld = RunStage(r);
  ExpectVecNear(outHeld[0].handWorld, arms[0].handWorld, 1e-6f);
}

// Mirrored hands (with a mirrored anchor) give the mirrored result.
TEST(ArmPair, MirroredHandsGiveTheMirroredResult) {
  const EffectorShape shape = SphereHand();
  PosedSurface source, mirroredSource;
  std::array<ArmChain, 2> arms = ReachingArms(0.07f);
  arms[0].handWorld += glm::vec3(0.01f, 0.02f, -0.01f);
  std::array<ArmChain, 2> mirrored;
  for (int a = 0; a < 2; ++a)
    mirrored[1 - a] = {Mirror(arms[a].shoulderWorld), Mirror(arms[a].elbowWorld),
                       Mirror(arms[a].handWorld)};
  RefineArmPair r = HandsStage(arms, 0.05f, &shape, &source);
  const glm::vec3 a(0.04f, -1, -1), b(0.04f, 1, -1), c(0.06f, 0, 2);
  const PosedSurface trunk = PlaneTrunk(a, b, c);
  const PosedSurface mirroredTrunk = PlaneTrunk(Mirror(a), Mirror(c), Mirror(b));
  HandAnchorOnElement plane;
  plane.known = true;
  plane.distance = 0.025f;
  r.hands.anchors[0] = plane;
  r.hands.trunkSurface = &trunk;
  RefineArmPair m = HandsStage(mirrored, 0.05f, &shape, &mirroredSource);
  m.hands.anchors[1] = plane;
  m.hands.trunkSurface = &mirroredTrunk;
  const std::array<ArmChain, 2> out = RunStage(r);
  const std::array<ArmChain, 2> outMirrored = RunStage(m);
  EXPECT_GT(glm::length(out[1].handWorld - arms[1].handWorld), 1e-3f);  // it did move
  for (int a = 0; a < 2; ++a) {
    ExpectVecNear(outMirrored[1 - a].elbowWorld, Mirror(out[a].elbowWorld), 1e-6f);
    ExpectVecNear(outMirrored[1 - a].handWorld, Mirror(out[a].handWorld), 1e-6f);
  }
}

// As the source hands come together (0.06 of the height apart to 0.06 into each other), the
// refined hands move continuously: the largest move between neighbouring source poses halves
// with the step (a jump would not), and stays within 10 times the step (the pair's weight ramps
// over 3.5 % of the height, the forearms' over 2.3 %).
float WorstHandMove(const EffectorShape& shape, float step) {
  PosedSurface source;
  const std::array<ArmChain, 2> arms = ReachingArms(0.07f);
  glm::vec3 previous(0.0f);
  float worst = 0.0f;
  const int steps = static_cast<int>(std::lround(0.06f / step));
  for (int k = 0; k <= steps; ++k) {
    const float sourceX = 0.08f - k * step;
    const std::array<ArmChain, 2> out = RunStage(HandsStage(arms, sourceX, &shape, &source));
    if (k > 0) worst = std::max(worst, glm::length(out[0].handWorld - previous));
    previous = out[0].handWorld;
  }
  return worst;
}

TEST(ArmPair, ContinuousAsTheSourceHandsMeet) {
  const EffectorShape shape = SphereHand();
  const float coarse = WorstHandMove(shape, 2.5e-4f);
  const float fine = WorstHandMove(shape, 1.25e-4f);
  std::printf("largest hand move per source step: %.3g m (step 2.5e-4), %.3g m (1.25e-4)\n",
              coarse, fine);
  EXPECT_GT(coarse, 0.0f);
  EXPECT_LT(fine, 0.6f * coarse);
  EXPECT_LT(coarse, 10.0f * 2.5e-4f);
}

TEST(ArmPair, RoundsZeroChangesNothing) {
  const std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  const PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  RefineArmPair r = Stage(arms, &source);
  r.rounds = 0;
  const std::array<ArmChain, 2> out = RunStage(r);
  EXPECT_EQ(out[0].handWorld, arms[0].handWorld);
  EXPECT_EQ(out[1].elbowWorld, arms[1].elbowWorld);
}

void ExpectInvalid(const RefineArmPair& r, const char* fragment) {
  std::array<ArmChain, 2> out;
  RefineArmPair stage = r;
  stage.output = &out;
  const Status status = stage.Validate();
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find(fragment), std::string::npos) << status.message();
}

TEST(ArmPair, ZeroLengthBone) {
  std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  arms[1].elbowWorld = arms[1].shoulderWorld;
  const PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  ExpectInvalid(Stage(arms, &source), "ZeroLengthBone: the right arm has a bone of length 0");
}

TEST(ArmPairValidate, EachBadField) {
  const std::array<ArmChain, 2> arms = CrossedArms(0.03f);
  PosedSurface source = SurfaceOf(CrossedArms(0.3f));
  const RefineArmPair good = Stage(arms, &source);
  {
    RefineArmPair r = good;
    r.sourceSurface = nullptr;
    ExpectInvalid(r, "sourceSurface is null");
  }
  {
    RefineArmPair r = good;
    r.output = nullptr;
    const Status status = r.Validate();
    EXPECT_NE(status.message().find("output is null"), std::string::npos) << status.message();
  }
  {
    RefineArmPair r = good;
    r.heightRatio = 0.0f;
    ExpectInvalid(r, "heightRatio must be positive and finite");
  }
  {
    RefineArmPair r = good;
    r.sourceHeight = std::nanf("");
    ExpectInvalid(r, "sourceHeight must be positive and finite");
  }
  {
    RefineArmPair r = good;
    r.orderNoGap = r.orderFullGap;
    ExpectInvalid(r, "orderFullGap and orderNoGap must be finite with 0 <= full < no");
  }
  {
    RefineArmPair r = good;
    r.orderFadeIn = 0.0f;
    ExpectInvalid(r, "orderFadeIn must be positive and finite");
  }
  {
    RefineArmPair r = good;
    r.handsNoGap = r.handsFullGap;
    ExpectInvalid(r, "handsFullGap and handsNoGap must be finite with 0 <= full < no");
  }
  {
    RefineArmPair r = good;
    r.handsDeadBand = -1.0f;
    ExpectInvalid(r, "handsDeadBand must be finite and >= 0");
  }
  {
    RefineArmPair r = good;
    r.hands.sourceHandWorld[1].y = std::nanf("");
    ExpectInvalid(r, "hands: the right hand is not finite");
  }
  {
    RefineArmPair r = good;
    r.hands.anchors[1].known = true;
    ExpectInvalid(r, "hands: an anchor on the trunk needs trunkSurface");
  }
  {
    RefineArmPair r = good;
    r.rounds = kMaxArmPairRounds + 1;
    ExpectInvalid(r, "rounds 17 is outside [0, 16]");
  }
  {
    RefineArmPair r = good;
    r.targetForwardWorld = {0, 0, 2};
    ExpectInvalid(r, "the forward directions must be finite unit vectors");
  }
  {
    RefineArmPair r = good;
    r.arms[0].handWorld.y = std::nanf("");
    ExpectInvalid(r, "left arm is not finite");
  }
  {
    RefineArmPair r = good;
    r.lowerRadius[1] = -0.01f;
    ExpectInvalid(r, "right arm: radii must be finite and >= 0");
  }
  {
    RefineArmPair r = good;
    r.handAnchors[0].weight = 1.5f;
    ExpectInvalid(r, "left arm: hand anchor weight must be in [0, 1]");
  }
  {
    RefineArmPair r = good;
    r.handAnchors[1].segment = LimbSegment::kLeftUpperArm;
    r.handAnchors[1].axisDistance = std::nanf("");
    ExpectInvalid(r, "right arm: hand anchor axisDistance must be finite and >= 0");
  }
  {
    RefineArmPair r = good;
    r.handAnchors[0].weight = 1.0f;
    r.handAnchors[0].segment = LimbSegment::kLeftLowerArm;  // its own arm
    ExpectInvalid(r, "left arm: hand anchor segment must be one of the other arm's");
  }
  {
    RefineArmPair r = good;
    PosedSurface bad = source;
    bad.capsules[Index(LimbSegment::kRightLowerArm)].radius = std::nanf("");
    r.sourceSurface = &bad;
    ExpectInvalid(r, "sourceSurface: arm capsule 3 is not finite");
  }
  {
    RefineArmPair r = good;
    TrunkClearances clearances;
    clearances.arms[1].active = true;
    clearances.arms[1].elbowBound = std::nanf("");
    r.clearances = &clearances;
    ExpectInvalid(r, "clearances: an active clearance is not finite");
  }
}

}  // namespace
}  // namespace egomap
