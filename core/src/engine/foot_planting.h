// Feet on the floor (docs/choices.md "Floor and foot planting"): the floor as one more reference
// element for the feet, and online foot planting. The retargeter's only temporal state lives here
// (FootPlantingState): contacts are detected on the source alone from the current and past frames
// (no look-ahead), so the retargeter stays online; Retargeter::Reset() clears it.
//
// - Floor: each character's floor is its lowest skin point at rest (Character::floorY). A foot
//   whose source sole is within floorBand of the source floor moves vertically to put its sole at
//   the target floor plus the source sole's height times the hips-height ratio (a foot on the
//   source floor is on the target's; 10 cm up is 10 cm x the scale up), fading out to floorBand x
//   2; the sole never goes further under the floor than the source's does (SoleLifts). Knees and
//   hands too, by the same rule on their lowest points: the hips take the knees' move (the body
//   rests on its knees; a kneeling leg's foot then follows by its shank), the arm the hand's.
// - Planting: a heel or toe is planted while it is low and slow on the source (hysteresis: it
//   enters below plantHeight / plantSpeed and leaves above releaseHeight / releaseSpeed). While
//   planted its horizontal position on the target moves from where it was at the plant, each
//   frame by the shorter of the source point's step times the stride ratio and the base
//   retarget's point's step (the least of the segment between them): 0 on a still source foot;
//   both are the motion back where source = target or the target is the source scaled.
//   The hold is on the solved point, so the leg gate's fade does not move a planted foot; it
//   gives way where the leg's ankle touches an element or a hand or the other foot touches the
//   leg (holdWeight). The foot turns about its held point (the toe where the heel is not held).
//   On release the correction fades out over releaseSeconds (smoothstep).
// - The foot is moved (heel translation, heel-to-toe turn) and the leg re-solved by the limb IK;
//   when a moved ankle is beyond maxReachFraction of the leg's reach the hips go down first.
#pragma once
#include <array>

#include "egomap/character.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

// Where a character's heel and toe are: a point fixed in the frame of the joint that carries it
// (the foot for the heel, the toes for the toe when there is a toes joint). At rest both are on
// the floor: the heel under the ankle, the toe under the toes joint (else ahead of the ankle by
// kFootToeReachRatio of the height). The one place that says where the contact points are.
struct FootContactPoint {
  int joint = -1;              // skeleton joint carrying the point
  glm::vec3 offsetLocal{0.0f};  // in that joint's frame (its world matrix's inverse)
};
// The sole: the foot effector's support points and its heel, sole and toe-tip contact points
// (body_surface.h, fitted to the skin or estimated),
// each carried by the toes joint when it lies beyond it at rest, else by the foot, as the skin's
// toes follow the toes joint; without a calibrated effector, the heel and the toe. Its lowest
// point is what stands on the floor whatever the foot's pitch and roll: the heel and toe points
// are on the floor only near the rest orientation (on khronos_CesiumMan the skin went 13 cm
// below them).
constexpr int kSolePointCount = kEffectorDirectionCount + kContactPointCount;
struct FootContactPoints {
  // [side][0 heel, 1 toe]; side 0 left, 1 right.
  std::array<std::array<FootContactPoint, 2>, 2> points;
  std::array<std::array<FootContactPoint, kSolePointCount>, 2> sole;  // [side][point]
  std::array<int, 2> soleCount{{0, 0}};
};
constexpr float kFootToeReachRatio = 0.07f;
FootContactPoints ComputeFootContactPoints(const Character& character);

// World position of a contact point under the skeleton's world matrices.
inline glm::vec3 ContactPointWorld(const FootContactPoint& point, Span<const glm::mat4> globalWorld) {
  return glm::vec3(globalWorld[point.joint] * glm::vec4(point.offsetLocal, 1.0f));
}
// The lowest of a foot's sole points along `up` under the skeleton's world matrices.
float LowestSoleHeight(const FootContactPoints& points, int side, Span<const glm::mat4> globalWorld,
                       const glm::vec3& up);

// The floor is a reference element for knees and hands too (docs/choices.md "Knees and hands
// on the floor"): the height along up of a knee's lowest point (the joint less the leg's radius
// there, EgocentricJointRadius: a sphere about the joint, whatever the leg's turn) and of a
// hand's (its effector's support and contact points, body_surface.h; the joint less the
// forearm's radius without a calibrated effector), world metres.
float LowestKneeHeight(const Character& character, int leg, Span<const glm::mat4> globalWorld);
float LowestHandHeight(const Character& character, int arm, Span<const glm::mat4> globalWorld);

struct FootPlantingOptions {
  // Shares of the source height, and heights per second.
  float plantHeight = 0.015f;
  float releaseHeight = 0.025f;
  float plantSpeed = 0.05f;
  float releaseSpeed = 0.1f;
  float floorBand = 0.05f;  // feet, knees and hands alike
  float releaseSeconds = 0.2f;
  float maxReachFraction = 0.985f;
  float maxDropSpeed = 0.01f;  // heights per second
};

// One frame of a contact point's detection on the source (hysteresis): planted when it was not
// and is below plantHeight and plantSpeed, still planted while below releaseHeight and
// releaseSpeed. Height above the source floor in metres, horizontal speed in metres per second.
// The eval's planted frames use it too (foot_metrics.h).
inline bool ContactPlanted(bool wasPlanted, float height, float speed, float sourceHeight,
                           const FootPlantingOptions& o) {
  return wasPlanted ? (height < o.releaseHeight * sourceHeight && speed < o.releaseSpeed * sourceHeight)
                    : (height < o.plantHeight * sourceHeight && speed < o.plantSpeed * sourceHeight);
}

// Per contact point, carried from frame to frame.
struct ContactPointState {
  glm::vec3 previousSourceWorld{0.0f};
  glm::vec3 previousBaseWorld{0.0f};  // the point on the base retarget's pose
  glm::vec3 heldWorld{0.0f};          // where the hold is (horizontally) while planted
  glm::vec3 releaseCorrectionWorld{0.0f};  // horizontal correction when released
  glm::vec3 correctionWorld{0.0f};         // horizontal correction applied this frame
  float releaseLeft = 0.0f;                // seconds of the release fade left
  bool planted = false;
};
struct FootPlantingState {
  std::array<std::array<ContactPointState, 2>, 2> points{};  // [side][heel, toe]
  float hipsDrop = 0.0f;  // metres, applied on the last frame
  bool havePrevious = false;
  bool haveDrop = false;
};

// A cut in the source (a seek, a loop, a teleport, a different pose): its hips turn by more than
// kCutTurnRadians in a frame or move faster than kCutSpeed heights per second, which no body
// does. The temporal state is then forgotten, as Retargeter::Reset() would: the frame after a cut
// is the same as a first frame (also a source turned as a whole gives the turned result).
constexpr float kCutTurnRadians = 1.0471976f;  // 60 degrees
constexpr float kCutSpeed = 10.0f;
struct SourceCutDetector {
  glm::vec3 previousHipsWorld{0.0f};
  glm::quat previousHipsRotationWorld{1, 0, 0, 0};
  bool have = false;
  // True when this frame is a cut from the previous one; remembers this frame.
  bool Step(const glm::mat4& hipsWorld, float sourceHeight, float frameSeconds);
};

// One frame, after the rest of the retargeter: moves the target's hips and legs in place.
struct PlantFeet {
  const Character* source = nullptr;
  const Character* target = nullptr;
  const FootContactPoints* sourcePoints = nullptr;
  const FootContactPoints* targetPoints = nullptr;
  Span<const glm::mat4> sourceGlobalWorld;
  // The heel and toe points ([side][heel, toe], ComputeFootContactPoints) on the base retarget's
  // pose (METHOD.md section 6), before the egocentric stages: the hold's other measure of a
  // planted foot's motion (HorizontalCorrection).
  std::array<std::array<glm::vec3, 2>, 2> baseContactWorld{};
  float frameSeconds = 1.0f / 30.0f;
  float hipsHeightRatio = 1.0f;  // vertical scale (the floor distance)
  float strideRatio = 1.0f;      // horizontal scale (the planted creep)
  glm::quat facingSourceToTarget{1, 0, 0, 0};
  // Per leg (0 left, 1 right), how much of the floor and the holding applies: 1 - the leg's
  // contact weight (leg_contact.h). A leg near another element (a knee on the other knee, a hand
  // on the knee, a foot on the knee) keeps the egocentric solution the rest of the body was solved
  // against: moving it afterwards took the alien's hands off its knees (0.9 -> 2.0 % of the
  // height on sitting_hands_on_knees).
  std::array<float, 2> legWeight{{1.0f, 1.0f}};
  // Per leg, how much of the planted hold applies: 1 - its hold contact weight (leg_contact.h,
  // LegHoldContactWeights). A leg gated in by its knee alone (knees together, CMU 05_03) keeps
  // its foot planted; letting the egocentric leg's fade move it slid the feet twice the baseline's.
  std::array<float, 2> holdWeight{{1.0f, 1.0f}};
  FootPlantingOptions options;
  // In/out: every target joint.
  Span<Transform> targetLocal;
  Span<glm::mat4> targetGlobalWorld;
  // Scratch of the target's joint count (ForwardKinematicsWithGlobalRotations).
  Span<glm::quat> scratchRotationWorld;
  Span<unsigned char> scratchHasRotation;
  FootPlantingState* state = nullptr;

  Status Validate() const;  // lists every failure
  Status Run() const;       // Validate() then the frame; the state is untouched on failure

 private:
  // Per foot: how far the moved foot (ankle goal, turn) must go up for its lowest sole point to
  // be no lower under the target's floor than the source's is under its own (scaled), and how
  // much it carries the body (1 where the source's sole is within releaseHeight of its floor, 0
  // from floorBand up).
  struct SoleFloor {
    std::array<float, 2> lift{{0.0f, 0.0f}};
    std::array<float, 2> support{{0.0f, 0.0f}};
  };
  SoleFloor SoleLifts(const std::array<glm::vec3, 2>& ankleGoal, const std::array<glm::quat, 2>& footTurn,
                      const std::array<int, 2>& footJoint) const;

  // Per foot: where its heel and toe should be this frame and the source point's state.
  struct FootGoal {
    std::array<glm::vec3, 2> currentWorld;  // heel, toe where the pose puts them
    std::array<glm::vec3, 2> goalWorld;
    bool moved = false;
    float plantWeight = 0.0f;  // 1 planted, fading to 0 over the release (the hips drop's weight)
    std::array<float, 2> holdWeight{{0.0f, 0.0f}};  // the same, per heel and toe
    float floorMove = 0.0f;    // how far the floor moves the foot up (the hips follow)
  };
  // Per foot: the ankle's goal and the foot's world turn; the hips' rise for the soles.
  struct AnkleGoals {
    std::array<glm::vec3, 2> ankleGoal;
    std::array<glm::quat, 2> footTurn;
    std::array<int, 2> footJoint{{-1, -1}};
    std::array<int, 2> hipJoint{{-1, -1}};
    bool anyMoved = false;
    float raise = 0.0f;
    float floorShift = 0.0f;  // the hips' move up with the carrying feet's floor
  };
  // Per knee: how far the floor moves it up (the source knee's lowest point above its floor,
  // scaled, over the target's floor) and how much it carries the body (as a foot's support);
  // the hips' move for the carrying knees (bilinear like the feet's floorShift) and how much the
  // knees carry in all, 1 - (1 - s0)(1 - s1).
  struct KneeFloor {
    std::array<float, 2> move{{0.0f, 0.0f}};
    std::array<float, 2> support{{0.0f, 0.0f}};
    float carry = 0.0f;
    float shift = 0.0f;
  };
  // The steps of Run(), in order.
  FootGoal FootGoalOf(int side, FootPlantingState* next) const;
  KneeFloor KneeFloorOf() const;
  // The planted hold, the release and its fade of one heel or toe; *fade is the release's weight.
  // `partner` is the other point of the same foot on the previous frame.
  glm::vec3 HorizontalCorrection(bool planted, const glm::vec3& sourceWorld, const glm::vec3& baseWorld,
                                 const glm::vec3& pointWorld, const ContactPointState& partner,
                                 ContactPointState* st, float* fade) const;
  AnkleGoals AnkleGoalsOf(std::array<FootGoal, 2>* goals, const KneeFloor& knees) const;
  float HipsDrop(const std::array<FootGoal, 2>& goals, const AnkleGoals& feet, const KneeFloor& knees,
                 FootPlantingState* next) const;
  void MoveHips(float hipsUp) const;
  void TurnLegs(const std::array<FootGoal, 2>& goals, const AnkleGoals& feet, const KneeFloor& knees,
                float hipsUp) const;
  // Each hand near the source floor put at its scaled height above the target's by the arm
  // (the two-bone least turn of the legs; the hand keeps its world rotation).
  void HandsOntoFloor() const;
};

}  // namespace egomap
