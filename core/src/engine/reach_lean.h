// The reach lean (docs/choices.md "Reach lean"): where a hand's egocentric target on the legs lies
// beyond its arm's reach (a long trunk with short arms reaching for the knees), the trunk turns
// forward about the spine joint until the shoulder is near enough. METHOD.md maps only the limbs;
// this extension is off in the paper's plain method.
#pragma once
#include "egomap/math.h"

namespace egomap {

// The share of the reach a target may need before the trunk leans: the limb IK's soft reach band
// starts near full extension (docs/planes-and-ik.md).
constexpr float kLeanExtension = 0.97f;

struct ReachLeanArm {
  glm::vec3 shoulderWorld{0.0f};
  glm::vec3 handTargetWorld{0.0f};
  float reach = 0.0f;  // upper arm + forearm length
  // How far the source's own arm is extended this frame (|hand - shoulder| / reach): the target
  // may be as extended as that, so source = target never leans.
  float sourceExtension = 0.0f;
  // The extension the target may need before the turn: max(this, sourceExtension) x reach.
  float allowedExtension = kLeanExtension;
  // How much the hand's target is a contact on the legs, in [0, 1]: its importance share on the
  // leg capsules (a target on the trunk or the other arm turns with the trunk, so leaning toward
  // it gains nothing) times the source hand's contact with them. The arm's angle is scaled by it.
  float legShare = 0.0f;
};

struct ReachLean {
  glm::vec3 pivotWorld{0.0f};             // the spine joint: the trunk turns about it
  glm::vec3 leftWorld{1.0f, 0.0f, 0.0f};  // the body's left (unit): a positive turn is forward
  ReachLeanArm arms[2];
  float maxAngle = 0.7854f;  // radians (45 degrees)

  // Per arm, the smallest forward turn in [0, maxAngle] that brings its hand target within
  // max(kLeanExtension, sourceExtension) x reach of its shoulder, or, where no turn does, the
  // smallest turn that comes closest, times the arm's legShare and times
  // smoothstep(kLeanBeyondFrom, kLeanBeyondFull) of how far upright the target lies beyond the
  // full reach (share of the reach); the larger of the two arms'. 0 when both are within reach.
  // Continuous in its inputs.
  float Angle() const;
};

// A hand target beyond the full reach upright by less than 3 % of it gets no lean, from 6 % the
// whole one (smoothstep between): the straight arm ends that little short along the thigh and
// the forearm rests on it, where the lean bends the arm and the elbow swings out toward its
// target, lifting the forearm off (child_02 of the body sweep: 1-2 % beyond, 56 -> 30 of 60
// contacts with a lean; the short-armed and stocky bodies that need one are 8-18 % beyond).
constexpr float kLeanBeyondFrom = 0.03f;
constexpr float kLeanBeyondFull = 0.06f;

// The hand's importance share on the leg capsules over which its lean ramps from none to full.
constexpr float kLeanLegShareFrom = 0.6f;
constexpr float kLeanLegShareFull = 0.9f;

// The source hand's gap to the leg capsules (share of the source height) over which the leg share
// fades from full to none: a hand resting on the thigh leans the trunk, a hand swinging past it
// (CMU 01_01, walking) does not. The leg gate's contact band (leg_contact.h).
constexpr float kLeanFullContactGap = 0.015f;
constexpr float kLeanNoContactGap = 0.03f;

// The source arm's extension over which the lean fades out: a straight source arm (walking, the
// hands hanging by the thighs) does not reach for its contact, its length puts the hand there.
constexpr float kLeanStraightFrom = 0.9f;
constexpr float kLeanStraight = 0.97f;

// The lean turns at most this fast (radians per second): the wanted angle falls from 13 degrees to
// none in two frames where a source hand leaves the knee, a 6.8 cm jump of the alien's head.
constexpr float kLeanRadiansPerSecond = 0.25f;

// The angle carried from frame to frame (part of the retargeter's temporal state).
struct ReachLeanState {
  float angle = 0.0f;
  bool have = false;
};
// One frame: `wanted` approached at `radiansPerSecond` from the state's angle; the first frame
// after a reset takes `wanted`. A wanted angle that is not finite counts as none.
float StepReachLean(float wanted, float frameSeconds, ReachLeanState* state,
                    float radiansPerSecond = kLeanRadiansPerSecond);

// The seated thigh's rise (docs/choices.md "Seated thighs rise"): where the leaned trunk still
// leaves a hand's target on a seated thigh beyond the arm's reach (a trunk long for the legs),
// that leg turns knee-up about its hip. Turning the thigh up by a about the hip's left axis moves
// the target as turning the shoulder forward by a about the hip does, so the angle is
// ReachLean::Angle() with the hip as the pivot.
constexpr float kRaiseMaxAngle = 1.0472f;  // radians (60 degrees)
// The rise brings the target within this x reach, not the lean's 0.97: the arm stays straight and
// the slower lean does the bend, which the arm magnifies into the elbow's swing.
constexpr float kRaiseExtension = 1.03f;
// The knee and foot move |joint - hip| x this a second: under the continuity test's allowance.
constexpr float kRaiseRadiansPerSecond = 0.7f;
// A thigh is seated when the source's points at most kRaiseSeatedBelow below the horizontal (full
// rise), standing from kRaiseStandingBelow (none; smoothstep between): a standing leg carries the
// body, and hands on a standing thigh (hands_on_hips) must not lift it.
constexpr float kRaiseSeatedBelow = 0.4363f;    // 25 degrees
constexpr float kRaiseStandingBelow = 0.7854f;  // 45 degrees

}  // namespace egomap
