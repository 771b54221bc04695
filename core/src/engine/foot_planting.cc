// Floor and foot planting (foot_planting.h; docs/choices.md "Floor and foot planting").
#include "engine/foot_planting.h"

#include <cmath>
#include <string>

#include "engine/base_retarget.h"
#include "engine/denormalization.h"  // EgocentricJointRadius
#include "egomap/body_surface.h"
#include "engine/limb_ik.h"  // kIkSoftReachFraction
#include "egomap/math.h"

namespace egomap {

namespace {

constexpr HumanBone kFootBone[2] = {HumanBone::kLeftFoot, HumanBone::kRightFoot};
constexpr HumanBone kToesBone[2] = {HumanBone::kLeftToes, HumanBone::kRightToes};
constexpr Limb kLeg[2] = {Limb::kLeftLeg, Limb::kRightLeg};
constexpr Limb kArm[2] = {Limb::kLeftArm, Limb::kRightArm};

// The hips' move for two carriers (feet or knees) that the floor moves by m0 and m1 and that
// carry the body by s0 and s1: the smaller of two moves the same way (the rest is left to the
// limbs), one carrier alone its own move, bilinear in the supports so it is continuous.
float CommonShift(float s0, float s1, float m0, float m1) {
  const float common = m0 > 0.0f && m1 > 0.0f ? std::min(m0, m1) : m0 < 0.0f && m1 < 0.0f ? std::max(m0, m1) : 0.0f;
  return s0 * s1 * common + s0 * (1.0f - s1) * m0 + (1.0f - s0) * s1 * m1;
}

// Share of the target height taken off every correction (see PlantFeet::Run).
constexpr float kDeadBand = 1e-5f;
// Weight of the forward-knee bend axis against the leg's own (sine of the bend), LimbOntoGoal.
constexpr float kStraightLegHint = 0.1f;

glm::vec3 Horizontal(const glm::vec3& v, const glm::vec3& up) { return v - glm::dot(v, up) * up; }

// The point of the segment [a, b] nearest the origin (continuous in a and b; a where a = b).
glm::vec3 LeastOnSegment(const glm::vec3& a, const glm::vec3& b) {
  const glm::vec3 ab = b - a;
  const float length2 = glm::dot(ab, ab);
  if (!(length2 > 0.0f)) return a;
  return a + std::max(0.0f, std::min(1.0f, -glm::dot(a, ab) / length2)) * ab;
}

FootContactPoint PointOn(const Character& c, int joint, glm::vec3 restWorld) {
  FootContactPoint p;
  p.joint = joint;
  p.offsetLocal = glm::vec3(glm::inverse(c.restGlobal[joint]) * glm::vec4(restWorld, 1.0f));
  return p;
}

// The two-bone IK of the planting (legs, and arms for the hands on the floor): the least
// rotation of the limb that puts its end on the goal; `kneeForward` is the way the mid joint
// points (knees forward, elbows back).
// The knee bends in its own plane to the goal's distance (softly clamped over the last
// kIkSoftReachFraction of the reach, so a leg never snaps straight), then the whole leg turns
// about the hip onto the goal. A correction of a few millimetres turns the bones by as little;
// the limb IK's swivel choice would re-pick the knee's plane of a nearly straight leg. World
// turns of the thigh and of the shank.
void LimbOntoGoal(const glm::vec3& hip, const glm::vec3& knee, const glm::vec3& ankle,
                 const glm::vec3& goal, const glm::vec3& kneeForward, glm::quat* thighTurn,
                 glm::quat* shankTurn) {
  const glm::vec3 u = knee - hip, v = ankle - knee;
  const float l1 = glm::length(u), l2 = glm::length(v);
  // Bend axis: the knee's plane, the forward knee's where the leg is (nearly) straight, so
  // the axis does not turn over where a standing leg passes straight (bends below ~6 degrees).
  glm::vec3 axis = glm::cross(u, v) + kStraightLegHint * l1 * l2 * glm::cross(kneeForward, v / l2);
  const float axisLength = glm::length(axis);
  axis = axisLength > 0.0f ? axis / axisLength : glm::vec3(1, 0, 0);
  const float reach = l1 + l2, band = kIkSoftReachFraction * reach;
  float d = glm::length(goal - hip);
  // The soft clamp starts at the leg's own extension when that is already in the band.
  const float knee0 = std::max(reach - band, std::min(glm::length(ankle - hip), reach));
  const float rest = reach - knee0;
  if (d > knee0) d = rest > 0.0f ? knee0 + rest * (1.0f - std::exp(-(d - knee0) / rest)) : knee0;
  d = std::max(d, std::fabs(l1 - l2) + band);
  // Angles between the thigh and shank directions, in forms that stay accurate near straight:
  // d^2 = (l1 + l2)^2 - 4 l1 l2 sin^2(bend / 2).
  const float halfSine = std::sqrt(std::max(0.0f, (reach - d) * (reach + d)) / (4.0f * l1 * l2));
  const float bendGoal = 2.0f * std::asin(std::min(1.0f, halfSine));
  // The unsigned bend: a knee bent slightly backwards (khronos_CesiumMan standing) ends short
  // of the goal's bend by twice its backward bend (the ankle 0.4 cm past its goal), but the turn
  // is 0 at the leg's own distance, so a tiny correction stays tiny. Flipping such a knee forward
  // at once moved it by a centimetre for a millimetre of goal (foot_touching_knee onto bighead
  // lost a contact), and repeating the turn amplifies a millimetre near that point eightfold (a
  // 1.6 cm knee pop onto the child).
  const float bendNow = std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v));
  const glm::quat bend = glm::angleAxis(bendGoal - bendNow, axis);
  const glm::vec3 ankleBent = knee + bend * v;
  const glm::quat swing = RotationBetween(glm::normalize(ankleBent - hip), glm::normalize(goal - hip));
  *thighTurn = swing;
  *shankTurn = glm::normalize(swing * bend);
}

}  // namespace

bool SourceCutDetector::Step(const glm::mat4& hipsWorld, float sourceHeight, float frameSeconds) {
  const glm::vec3 position = PositionOf(hipsWorld);
  const glm::quat rotation = glm::normalize(RotationOf(hipsWorld));
  const bool cut =
      have && (std::fabs(glm::dot(rotation, previousHipsRotationWorld)) < std::cos(0.5f * kCutTurnRadians) ||
               glm::length(position - previousHipsWorld) > kCutSpeed * sourceHeight * frameSeconds);
  previousHipsWorld = position;
  previousHipsRotationWorld = rotation;
  have = true;
  return cut;
}

FootContactPoints ComputeFootContactPoints(const Character& c) {
  FootContactPoints out;
  const glm::vec3 up = c.upWorld;
  for (int side = 0; side < 2; ++side) {
    const int foot = c.resolvedJoint[Index(kFootBone[side])];
    const glm::vec3 ankle = PositionOf(c.restGlobal[foot]);
    const auto onFloor = [&](glm::vec3 p) { return p + (c.floorY - glm::dot(p, up)) * up; };
    out.points[side][0] = PointOn(c, foot, onFloor(ankle));
    const int toes = c.humanoid[kToesBone[side]];
    if (toes >= 0) {
      out.points[side][1] = PointOn(c, toes, onFloor(PositionOf(c.restGlobal[toes])));
    } else {
      out.points[side][1] =
          PointOn(c, foot, onFloor(ankle + kFootToeReachRatio * c.height * c.forwardWorld));
    }
    // The sole: the effector's points, the toes joint carrying those beyond it.
    const EffectorShape& shape = c.surface.effector[Index(kLeg[side])];
    if (!shape.calibrated) {
      out.sole[side][0] = out.points[side][0];
      out.sole[side][1] = out.points[side][1];
      out.soleCount[side] = 2;
      continue;
    }
    const HumanBone footBone = kFootBone[side];
    const glm::vec3 toesWorld = toes >= 0 ? PositionOf(c.restGlobal[toes]) : ankle;
    for (int k = 0; k < kSolePointCount; ++k) {
      const glm::vec3 canonical = k < kEffectorDirectionCount
                                      ? shape.pointCanonical[k]
                                      : shape.contactPointCanonical[k - kEffectorDirectionCount];
      const glm::vec3 p = c.restPose.positionWorld[Index(footBone)] +
                          c.restPose.rotationWorld[Index(footBone)] * canonical;
      const bool onToes = toes >= 0 && glm::dot(p - toesWorld, toesWorld - ankle) > 0.0f;
      out.sole[side][k] = PointOn(c, onToes ? toes : foot, p);
    }
    out.soleCount[side] = kSolePointCount;
  }
  return out;
}

float LowestKneeHeight(const Character& c, int leg, Span<const glm::mat4> globalWorld) {
  const int knee = c.resolvedJoint[Index(LimbMidBone(kLeg[leg & 1]))];
  const float radius = EgocentricJointRadius(c.surface.capsuleRadius, 2 * Index(kLeg[leg & 1]));
  return glm::dot(PositionOf(globalWorld[knee]), c.upWorld) - radius;
}

float LowestHandHeight(const Character& c, int arm, Span<const glm::mat4> globalWorld) {
  const Limb limb = kArm[arm & 1];
  const HumanBone bone = LimbEndBone(limb);
  const glm::mat4& g = globalWorld[c.resolvedJoint[Index(bone)]];
  const glm::vec3 hand = PositionOf(g);
  const EffectorShape& shape = c.surface.effector[Index(limb)];
  if (!shape.calibrated)
    return glm::dot(hand, c.upWorld) - EgocentricJointRadius(c.surface.capsuleRadius, 2 * Index(limb) + 1);
  const glm::quat canonical = RotationOf(g) * c.jointToCanonical[Index(bone)];
  float lowest = 3.4e38f;
  for (const glm::vec3& p : shape.pointCanonical) lowest = std::min(lowest, glm::dot(hand + canonical * p, c.upWorld));
  for (const glm::vec3& p : shape.contactPointCanonical)
    lowest = std::min(lowest, glm::dot(hand + canonical * p, c.upWorld));
  return lowest;
}

float LowestSoleHeight(const FootContactPoints& points, int side, Span<const glm::mat4> globalWorld,
                       const glm::vec3& up) {
  float lowest = 3.4e38f;
  for (int k = 0; k < points.soleCount[side]; ++k)
    lowest = std::min(lowest, glm::dot(ContactPointWorld(points.sole[side][k], globalWorld), up));
  return lowest;
}

Status PlantFeet::Validate() const {
  std::string errors;
  if (!source) errors += "source is null; ";
  if (!target) errors += "target is null; ";
  if (!sourcePoints) errors += "sourcePoints is null; ";
  if (!targetPoints) errors += "targetPoints is null; ";
  if (!state) errors += "state is null; ";
  if (!(frameSeconds > 0.0f) || !std::isfinite(frameSeconds))
    errors += "frameSeconds must be a positive finite number; ";
  for (float w : legWeight)
    if (!(w >= 0.0f && w <= 1.0f)) errors += "legWeight must be in [0, 1]; ";
  if (!(hipsHeightRatio > 0.0f) || !std::isfinite(hipsHeightRatio))
    errors += "hipsHeightRatio must be positive; ";
  if (!(strideRatio > 0.0f) || !std::isfinite(strideRatio)) errors += "strideRatio must be positive; ";
  if (source) {
    const size_t n = static_cast<size_t>(source->skeleton.jointCount());
    if (sourceGlobalWorld.size() != n) errors += "sourceGlobalWorld has the wrong size; ";
    if (!(source->height > 0.0f)) errors += "the source height must be positive; ";
    if (sourcePoints) {
      for (const auto& foot : sourcePoints->points)
        for (const auto& p : foot)
          if (p.joint < 0 || static_cast<size_t>(p.joint) >= n)
            errors += "a source contact point has no joint; ";
      for (int side = 0; side < 2; ++side) {
        const int count = sourcePoints->soleCount[side];
        if (count < 1 || count > kSolePointCount) errors += "a source sole has no points; ";
        for (int k = 0; k < count && k < kSolePointCount; ++k) {
          const int joint = sourcePoints->sole[side][k].joint;
          if (joint < 0 || static_cast<size_t>(joint) >= n) errors += "a source sole point has no joint; ";
        }
      }
    }
  }
  if (target) {
    const size_t n = static_cast<size_t>(target->skeleton.jointCount());
    if (targetLocal.size() != n || targetGlobalWorld.size() != n || scratchRotationWorld.size() != n ||
        scratchHasRotation.size() != n)
      errors += "the target spans have the wrong size; ";
    if (!(target->height > 0.0f)) errors += "the target height must be positive; ";
    if (targetPoints) {
      for (const auto& foot : targetPoints->points)
        for (const auto& p : foot)
          if (p.joint < 0 || static_cast<size_t>(p.joint) >= n)
            errors += "a target contact point has no joint; ";
      for (int side = 0; side < 2; ++side) {
        const int count = targetPoints->soleCount[side];
        if (count < 1 || count > kSolePointCount) errors += "a target sole has no points; ";
        for (int k = 0; k < count && k < kSolePointCount; ++k) {
          const int joint = targetPoints->sole[side][k].joint;
          if (joint < 0 || static_cast<size_t>(joint) >= n) errors += "a target sole point has no joint; ";
        }
      }
    }
  }
  if (errors.empty()) return Status::Ok();
  errors.resize(errors.size() - 2);
  return Status::Error("plant feet: " + errors);
}

PlantFeet::SoleFloor PlantFeet::SoleLifts(const std::array<glm::vec3, 2>& ankleGoal,
                                          const std::array<glm::quat, 2>& footTurn,
                                          const std::array<int, 2>& footJoint) const {
  const glm::vec3 upS = source->upWorld, upT = target->upWorld;
  const float hs = source->height;
  // A guessed floor under a guessed sole (a skeleton-only source onto a skinned target) says
  // nothing about a foot going through the ground: CMU 01_01's toe end goes 5.6 cm under the
  // floor its toes stand on. Then the target's sole stays on its floor; else the source's depth
  // is carried over scaled, like any floor distance (source = target stays exact).
  const bool carryDepth = source->floorFromSkin || !target->floorFromSkin;
  SoleFloor out;
  for (int side = 0; side < 2; ++side) {
    const float sourceSole = LowestSoleHeight(*sourcePoints, side, sourceGlobalWorld, upS) - source->floorY;
    out.support[side] =
        1.0f - Smoothstep(options.releaseHeight * hs, options.floorBand * hs, sourceSole);
    const float allowed =
        target->floorY + (carryDepth ? hipsHeightRatio * std::min(0.0f, sourceSole) : 0.0f);
    const glm::vec3 ankle = PositionOf(targetGlobalWorld[footJoint[side]]);
    float lowest = 3.4e38f;
    for (int k = 0; k < targetPoints->soleCount[side]; ++k) {
      const glm::vec3 p = ContactPointWorld(targetPoints->sole[side][k], targetGlobalWorld);
      lowest = std::min(lowest, glm::dot(ankleGoal[side] + footTurn[side] * (p - ankle), upT));
    }
    // The dead band keeps float noise from moving the identity.
    out.lift[side] = std::max(0.0f, allowed - lowest - kDeadBand * target->height);
  }
  return out;
}

PlantFeet::FootGoal PlantFeet::FootGoalOf(int side, FootPlantingState* next) const {
  const glm::vec3 upS = source->upWorld, upT = target->upWorld;
  const float hs = source->height, ht = target->height;
  FootGoal goal;
  const float sourceSole =
      LowestSoleHeight(*sourcePoints, side, sourceGlobalWorld, upS) - source->floorY;
  const float targetSole =
      LowestSoleHeight(*targetPoints, side, targetGlobalWorld, upT) - target->floorY;
  for (int k = 0; k < 2; ++k) {
    ContactPointState& st = next->points[side][k];
    const glm::vec3 s = ContactPointWorld(sourcePoints->points[side][k], sourceGlobalWorld);
    const glm::vec3 t = ContactPointWorld(targetPoints->points[side][k], targetGlobalWorld);
    const float height = glm::dot(s, upS) - source->floorY;
    const float speed =
        next->havePrevious ? glm::length(Horizontal(s - st.previousSourceWorld, upS)) / frameSeconds
                           : 0.0f;
    const bool planted = ContactPlanted(st.planted, height, speed, hs, options);
    float fade = 0.0f;
    const glm::vec3 horizontal = HorizontalCorrection(planted, s, baseContactWorld[side][k], t,
                                                      state->points[side][1 - k], &st, &fade);
    // The floor as an element, on the sole: the source sole's height above its floor, scaled,
    // above the target's floor (the same for heel and toe: the foot keeps the pitch the rotation
    // transfer gave it; turning it to the heel and toe heights turned the feet off the source's
    // and, where those points are not the sole, put the sole under the floor).
    const float floorWeight =
        1.0f - Smoothstep(options.floorBand * hs, 2.0f * options.floorBand * hs, sourceSole);
    const glm::vec3 vertical = floorWeight * (hipsHeightRatio * sourceSole - targetSole) * upT;
    st.planted = planted;
    st.correctionWorld = horizontal;
    st.previousSourceWorld = s;
    st.previousBaseWorld = baseContactWorld[side][k];
    // Float noise (1e-7 m where source = target) is not a correction: the first kDeadBand of
    // the height is taken off every move, continuously, so the identity stays exact.
    // The hold is weighted by the leg's hold contact, the floor by its contact: a leg gated in by
    // its knee alone (knees together) keeps its foot where it was planted.
    glm::vec3 move = holdWeight[side] * horizontal + legWeight[side] * vertical;
    const float length = glm::length(move);
    const float dead = kDeadBand * ht;
    move = length > dead ? move * ((length - dead) / length) : glm::vec3(0.0f);
    goal.currentWorld[k] = t;
    goal.goalWorld[k] = t + move;
    goal.moved = goal.moved || length > dead;
    goal.holdWeight[k] = holdWeight[side] * (planted ? 1.0f : fade);
    goal.plantWeight = std::max(goal.plantWeight, goal.holdWeight[k]);
    goal.floorMove = legWeight[side] * glm::dot(vertical, upT);
  }
  return goal;
}

PlantFeet::KneeFloor PlantFeet::KneeFloorOf() const {
  const float hs = source->height, ht = target->height;
  KneeFloor out;
  for (int side = 0; side < 2; ++side) {
    const float sourceKnee = LowestKneeHeight(*source, side, sourceGlobalWorld) - source->floorY;
    const float targetKnee = LowestKneeHeight(*target, side, targetGlobalWorld) - target->floorY;
    // As a foot's sole: on the source floor is on the target floor, h up is h x the hips-height
    // ratio up, fading out from floorBand to twice that; carrying from releaseHeight down.
    const float weight = 1.0f - Smoothstep(options.floorBand * hs, 2.0f * options.floorBand * hs, sourceKnee);
    out.move[side] = weight * (hipsHeightRatio * sourceKnee - targetKnee);
    out.support[side] = 1.0f - Smoothstep(options.releaseHeight * hs, options.floorBand * hs, sourceKnee);
  }
  // The body rests on its knees: the hips take their move (a kneeling leg's foot then follows
  // its shank, TurnLegs).
  out.carry = 1.0f - (1.0f - out.support[0]) * (1.0f - out.support[1]);
  const float shift = CommonShift(out.support[0], out.support[1], out.move[0], out.move[1]);
  out.shift = std::copysign(std::max(0.0f, std::fabs(shift) - kDeadBand * ht), shift);
  return out;
}

glm::vec3 PlantFeet::HorizontalCorrection(bool planted, const glm::vec3& sourceWorld,
                                          const glm::vec3& baseWorld, const glm::vec3& pointWorld,
                                          const ContactPointState& partner, ContactPointState* st,
                                          float* fade) const {
  const glm::vec3 upS = source->upWorld, upT = target->upWorld;
  // The fading correction of an earlier release: what a new plant starts from.
  glm::vec3 fading(0.0f);
  if (!st->planted && st->releaseLeft > 0.0f) {
    st->releaseLeft = std::max(0.0f, st->releaseLeft - frameSeconds);
    *fade = Smoothstep(0.0f, options.releaseSeconds, st->releaseLeft);
    fading = *fade * st->releaseCorrectionWorld;
  }
  if (planted) {
    if (!st->planted) {
      // A point planting beside a held one (the heel coming down on a planted toe) starts where
      // the held foot carries it: from the pose's own point the foot turned about the other and
      // the toe missed its hold by 2 cm (CMU 01_01 onto valid_White_F).
      st->heldWorld = pointWorld + (partner.planted ? partner.correctionWorld : fading);
    } else {
      // The hold keeps the planted foot's creep, not more: the least step between the source's
      // (scaled, turned into the target's facing) and the base retarget's. Both are the motion
      // back where source = target or the target is the source scaled, so the invariants hold;
      // where they differ the foot does the lesser. The source's alone slid more than the
      // baseline on CMU 01_01 onto valid_White_F (0.0218 against 0.0213 heights/s): the
      // baseline's feet creep less than the source's there.
      const glm::vec3 sourceStep =
          strideRatio * (facingSourceToTarget * Horizontal(sourceWorld - st->previousSourceWorld, upS));
      const glm::vec3 baseStep = Horizontal(baseWorld - st->previousBaseWorld, upT);
      st->heldWorld += LeastOnSegment(sourceStep, baseStep);
    }
    st->releaseLeft = 0.0f;
    return Horizontal(st->heldWorld - pointWorld, upT);
  }
  if (st->planted) {
    // Released this frame: the last correction fades out from here.
    st->releaseCorrectionWorld = st->correctionWorld;
    st->releaseLeft = options.releaseSeconds;
    *fade = 1.0f;
    return st->correctionWorld;
  }
  return fading;
}

PlantFeet::AnkleGoals PlantFeet::AnkleGoalsOf(std::array<FootGoal, 2>* goals, const KneeFloor& knees) const {
  const glm::vec3 upT = target->upWorld;
  const float ht = target->height;
  // The foot turned so the heel-to-toe line follows its goals, about the held point: the heel,
  // or the toe where it is held and the heel is not (a heel lifting off the floor). About the
  // heel alone, a planted toe went round with the heel's unheld motion: CMU 01_01 onto
  // khronos_RiggedFigure missed its held toe by up to 8 cm, slide 0.036 against the baseline's
  // 0.022 heights/s. The pivot moves between the two with the hold weights, so it is continuous.
  AnkleGoals out;
  for (int side = 0; side < 2; ++side) {
    const FootGoal& goal = (*goals)[side];
    out.footJoint[side] = target->resolvedJoint[Index(kFootBone[side])];
    out.hipJoint[side] = target->resolvedJoint[Index(LimbRootBone(kLeg[side]))];
    const glm::vec3 ankle = PositionOf(targetGlobalWorld[out.footJoint[side]]);
    out.ankleGoal[side] = ankle;
    out.footTurn[side] = glm::quat(1, 0, 0, 0);
    if (!goal.moved) continue;
    out.anyMoved = true;
    const glm::vec3 from = goal.currentWorld[1] - goal.currentWorld[0];
    const glm::vec3 to = goal.goalWorld[1] - goal.goalWorld[0];
    if (glm::length(from) > 1e-6f * ht && glm::length(to) > 1e-6f * ht)
      out.footTurn[side] = RotationBetween(glm::normalize(from), glm::normalize(to));
    const float toePivot = goal.holdWeight[1] * (1.0f - goal.holdWeight[0]);
    const glm::vec3 pivotNow = glm::mix(goal.currentWorld[0], goal.currentWorld[1], toePivot);
    const glm::vec3 pivotGoal = glm::mix(goal.goalWorld[0], goal.goalWorld[1], toePivot);
    out.ankleGoal[side] = pivotGoal + out.footTurn[side] * (ankle - pivotNow);
  }
  // The floor holds the sole (SoleLifts). The hips rise by the largest lift of a foot that
  // carries the body (its source sole near the floor): a straight standing leg shortened by 2.7 cm
  // bends its knee by 36 degrees (khronos_CesiumMan), the whole body rising keeps the pose and the
  // contacts between the legs. A foot that carries nothing rides up with the body; a carrying
  // foot stays where the floor wants it.
  const SoleFloor sole = SoleLifts(out.ankleGoal, out.footTurn, out.footJoint);
  // A foot whose knee carries the body (kneeling) reaches its sole lift by the shank.
  for (int side = 0; side < 2; ++side)
    out.raise = std::max(out.raise, (1.0f - knees.support[side]) * sole.support[side] * sole.lift[side]);
  // The hips follow the floor: where it moves both carrying feet the same way (the base
  // retarget's soles under or over the target floor), the hips move by the smaller of the two
  // moves (bilinear in the supports: one carrying foot alone moves them by its own), so the legs
  // keep the pose of the rotation transfer. Reaching by the knee alone bent a standing leg's knee
  // by ~10 degrees for 1.5 cm (rltonoli boca onto the shipped characters, whose base feet sink
  // up to 1.9 cm: leg drift 3.8-4.1 -> 6.2-7.0 degrees).
  const float shift =
      CommonShift(sole.support[0], sole.support[1], (*goals)[0].floorMove, (*goals)[1].floorMove);
  out.floorShift = std::copysign(std::max(0.0f, std::fabs(shift) - kDeadBand * ht), shift);
  // Where the knees carry the body, the hips follow them instead.
  out.floorShift = knees.shift + (1.0f - knees.carry) * out.floorShift;
  for (int side = 0; side < 2; ++side) {
    // A foot that carries nothing rides with the body.
    const float up = std::max(sole.lift[side], (1.0f - sole.support[side]) * out.raise) +
                     (1.0f - sole.support[side]) * out.floorShift;
    if (up == 0.0f) continue;
    out.ankleGoal[side] += up * upT;
    (*goals)[side].moved = true;
    out.anyMoved = true;
  }
  return out;
}

float PlantFeet::HipsDrop(const std::array<FootGoal, 2>& goals, const AnkleGoals& feet,
                          const KneeFloor& knees, FootPlantingState* next) const {
  const glm::vec3 upT = target->upWorld;
  const float ht = target->height;
  // The hips go down when a planted foot's goal is beyond the leg's reach (no straight-knee
  // pop), weighted by the plant's fade; a swinging foot takes what its leg reaches. The drop moves
  // at most maxDropSpeed: a millimetre of hips height bends a straight standing leg's knee by a
  // centimetre or more, and a need that vanishes in a frame (the other foot lifting) would pop it.
  float drop = 0.0f;
  for (int side = 0; side < 2; ++side) {
    if (!(goals[side].plantWeight > 0.0f)) continue;
    const int knee = target->resolvedJoint[Index(LimbMidBone(kLeg[side]))];
    const glm::vec3 hipNow = PositionOf(targetGlobalWorld[feet.hipJoint[side]]);
    const glm::vec3 kneeWorld = PositionOf(targetGlobalWorld[knee]);
    const glm::vec3 ankleWorld = PositionOf(targetGlobalWorld[feet.footJoint[side]]);
    const float full = glm::length(kneeWorld - hipNow) + glm::length(ankleWorld - kneeWorld);
    // Only what the goal asks beyond the leg's own extension (a straight standing leg stays),
    // measured on the leg as it is: the hips' rise and floor shift move the whole leg.
    const float reach = std::max(glm::length(ankleWorld - hipNow), options.maxReachFraction * full);
    const glm::vec3 w = hipNow + (feet.raise + feet.floorShift) * upT - feet.ankleGoal[side];
    if (glm::length(w) <= reach) continue;
    const float along = glm::dot(w, upT);
    const float disc = along * along - glm::dot(w, w) + reach * reach;
    // A kneeling leg's foot is reached by its shank: dropping would put the knees in the floor.
    drop = std::max(drop, (1.0f - knees.support[side]) * goals[side].plantWeight *
                              (disc >= 0.0f ? along - std::sqrt(disc) : along));
  }
  drop = std::max(0.0f, drop - kDeadBand * ht);
  if (next->haveDrop) {
    const float step = options.maxDropSpeed * ht * frameSeconds;
    drop = next->hipsDrop + std::max(-step, std::min(step, drop - next->hipsDrop));
  }
  next->hipsDrop = drop;
  next->haveDrop = true;
  return drop;
}

void PlantFeet::MoveHips(float hipsUp) const {
  const Skeleton& skel = target->skeleton;
  const int hips = target->resolvedJoint[Index(HumanBone::kHips)];
  for (size_t i = 0; i < scratchHasRotation.size(); ++i) scratchHasRotation[i] = 0;
  if (hipsUp == 0.0f) return;
  const int parent = skel.parents[hips];
  const glm::vec3 moveWorld = hipsUp * target->upWorld;
  targetLocal[hips].translation +=
      parent < 0 ? moveWorld : glm::vec3(glm::inverse(targetGlobalWorld[parent]) * glm::vec4(moveWorld, 0.0f));
  ForwardKinematicsWithGlobalRotations(skel, targetLocal, scratchRotationWorld, scratchHasRotation,
                                       targetGlobalWorld);
}

void PlantFeet::TurnLegs(const std::array<FootGoal, 2>& goals, const AnkleGoals& feet,
                         const KneeFloor& knees, float hipsUp) const {
  // Each leg turned onto its ankle goal with the least change (LimbOntoGoal), the foot turned.
  for (int side = 0; side < 2; ++side) {
    if (!goals[side].moved && hipsUp == 0.0f) continue;
    const Limb leg = kLeg[side];
    const int hip = feet.hipJoint[side], knee = target->resolvedJoint[Index(LimbMidBone(leg))];
    const int foot = feet.footJoint[side];
    const glm::vec3 kneeForward =
        RotationOf(targetGlobalWorld[hip]) * target->jointToCanonical[Index(LimbRootBone(leg))] *
        glm::vec3(0, 0, 1);
    glm::quat thighTurn, shankTurn;
    const glm::vec3 kneeWorld = PositionOf(targetGlobalWorld[knee]), ankleWorld = PositionOf(targetGlobalWorld[foot]);
    LimbOntoGoal(PositionOf(targetGlobalWorld[hip]), kneeWorld, ankleWorld, feet.ankleGoal[side], kneeForward,
                 &thighTurn, &shankTurn);
    // A knee that carries the body stays on the floor: its foot is turned onto the goal by the
    // shank alone, blended in by the knee's support.
    if (knees.support[side] > 0.0f && glm::length(ankleWorld - kneeWorld) > 0.0f &&
        glm::length(feet.ankleGoal[side] - kneeWorld) > 0.0f) {
      const glm::quat shankOnly = RotationBetween(glm::normalize(ankleWorld - kneeWorld),
                                                  glm::normalize(feet.ankleGoal[side] - kneeWorld));
      thighTurn = glm::slerp(thighTurn, glm::quat(1, 0, 0, 0), knees.support[side]);
      shankTurn = glm::slerp(shankTurn, shankOnly, knees.support[side]);
    }
    scratchRotationWorld[hip] = glm::normalize(thighTurn * RotationOf(targetGlobalWorld[hip]));
    scratchRotationWorld[knee] = glm::normalize(shankTurn * RotationOf(targetGlobalWorld[knee]));
    scratchRotationWorld[foot] = glm::normalize(feet.footTurn[side] * RotationOf(targetGlobalWorld[foot]));
    scratchHasRotation[hip] = scratchHasRotation[knee] = scratchHasRotation[foot] = 1;
  }
  ForwardKinematicsWithGlobalRotations(target->skeleton, targetLocal, scratchRotationWorld,
                                       scratchHasRotation, targetGlobalWorld);
}

void PlantFeet::HandsOntoFloor() const {
  const float hs = source->height, ht = target->height;
  bool any = false;
  for (size_t i = 0; i < scratchHasRotation.size(); ++i) scratchHasRotation[i] = 0;
  for (int side = 0; side < 2; ++side) {
    const float sourceHand = LowestHandHeight(*source, side, sourceGlobalWorld) - source->floorY;
    const float weight = 1.0f - Smoothstep(options.floorBand * hs, 2.0f * options.floorBand * hs, sourceHand);
    if (!(weight > 0.0f)) continue;
    const float targetHand = LowestHandHeight(*target, side, targetGlobalWorld) - target->floorY;
    float move = weight * (hipsHeightRatio * sourceHand - targetHand);
    // The dead band keeps float noise from moving the identity.
    move = std::copysign(std::max(0.0f, std::fabs(move) - kDeadBand * ht), move);
    if (move == 0.0f) continue;
    const Limb arm = kArm[side];
    const int shoulder = target->resolvedJoint[Index(LimbRootBone(arm))];
    const int elbow = target->resolvedJoint[Index(LimbMidBone(arm))];
    const int hand = target->resolvedJoint[Index(LimbEndBone(arm))];
    const glm::vec3 handWorld = PositionOf(targetGlobalWorld[hand]);
    // Elbows bend back: the upper arm's canonical -Z.
    const glm::vec3 elbowBack = RotationOf(targetGlobalWorld[shoulder]) *
                                target->jointToCanonical[Index(LimbRootBone(arm))] * glm::vec3(0, 0, -1);
    glm::quat upperTurn, lowerTurn;
    LimbOntoGoal(PositionOf(targetGlobalWorld[shoulder]), PositionOf(targetGlobalWorld[elbow]), handWorld,
                 handWorld + move * target->upWorld, elbowBack, &upperTurn, &lowerTurn);
    scratchRotationWorld[shoulder] = glm::normalize(upperTurn * RotationOf(targetGlobalWorld[shoulder]));
    scratchRotationWorld[elbow] = glm::normalize(lowerTurn * RotationOf(targetGlobalWorld[elbow]));
    scratchRotationWorld[hand] = glm::normalize(RotationOf(targetGlobalWorld[hand]));
    scratchHasRotation[shoulder] = scratchHasRotation[elbow] = scratchHasRotation[hand] = 1;
    any = true;
  }
  if (any)
    ForwardKinematicsWithGlobalRotations(target->skeleton, targetLocal, scratchRotationWorld,
                                         scratchHasRotation, targetGlobalWorld);
}

Status PlantFeet::Run() const {
  EGOMAP_RETURN_IF_ERROR(Validate());
  FootPlantingState next = *state;
  // 1. Contacts on the source and where the target's heel and toe go (floor, planting).
  std::array<FootGoal, 2> goals;
  for (int side = 0; side < 2; ++side) goals[side] = FootGoalOf(side, &next);
  next.havePrevious = true;
  // 2. The knees on the floor, the feet's goals with the sole held by the floor.
  const KneeFloor knees = KneeFloorOf();
  const AnkleGoals feet = AnkleGoalsOf(&goals, knees);
  if (!feet.anyMoved && !(next.hipsDrop > 0.0f) && feet.floorShift == 0.0f) {
    next.haveDrop = true;
  } else {
    // 3. The hips rise for the sole, follow the floor and drop for the reach.
    const float drop = HipsDrop(goals, feet, knees, &next);
    const float hipsUp = feet.raise + feet.floorShift - drop;
    MoveHips(hipsUp);
    // 4. The legs onto their ankle goals.
    TurnLegs(goals, feet, knees, hipsUp);
  }
  // 5. The hands on the floor.
  HandsOntoFloor();
  *state = next;
  return Status::Ok();
}

}  // namespace egomap
