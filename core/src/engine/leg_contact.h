// Legs that touch nothing follow the base retarget (docs/choices.md "Legs away from contact").
// A knee or ankle far from every surface element has its egocentric target blended from ~60
// candidates, each right about its own element only; on rigs whose leg capsules are much thicker
// than the space between the legs (robes, armour) the other leg's candidates alone put the knee
// half a metre out (quaternius Wizard, Robot). Where the source's leg touches nothing the rotation
// transfer is the right answer, so the limb IK's result is blended back to it.
#pragma once
#include <array>

#include "engine/egocentric_coordinates.h"

namespace egomap {

struct LegContactGateOptions {
  // Full egocentric solution where the source's knee or ankle gap to an element (other than its
  // own limb) is at most this share of the source height, the base retarget from noContactGap on
  // (smoothstep in between). A standing knee is 3-7 % of the height off the other thigh on the
  // mocap in ../shared (boca, entender, CMU 01_01); a foot on the other knee within 1 %.
  float fullContactGap = 0.015f;
  float noContactGap = 0.03f;
  // A foot reaching for the other thigh, the trunk or an arm (LegReachSourceGap; not the other
  // shank, beside which a standing foot stands, 4.3 % of the height on the shipped motions): full
  // egocentric from reachFullContactGap down, the base retarget from reachNoContactGap up, for
  // that foot's leg and the leg it reaches. With the knee's band alone, foot_touching_knee onto
  // the child lost 0.69 % of contact error against 0.40 % without the gate, on the frames where
  // the foot rises to the knee (a gap of 3-9 %, where the eval already counts a contact).
  float reachFullContactGap = 0.045f;
  float reachNoContactGap = 0.09f;
  // The weight moves at most frameSeconds / rampSeconds a frame: a knee resting on the other
  // (1.4 % of the height on the shipped performer) leaves it within two frames when that leg
  // lifts, and the jump from the egocentric leg to the base leg (2.4 cm onto the shipped alien)
  // would be a pop. Part of the retargeter's temporal state (Retargeter::Reset()).
  float rampSeconds = 0.2f;
};

// The weights carried from frame to frame; `have` false: the next frame takes its own weights.
struct LegGateState {
  std::array<float, 2> weight{{1.0f, 1.0f}};
  bool have = false;
};

// One frame: the weights this frame's gaps ask for, approached at the ramp's rate from `state`,
// which is updated. Returns them.
std::array<float, 2> StepLegGate(const std::array<float, 2>& wanted, float frameSeconds,
                                 const LegContactGateOptions& options, LegGateState* state);

// Per leg (0 left, 1 right): the weight of the egocentric limb solution against the base
// retarget's, from the source gaps |v| - r_J of the valid entries of the knee and ankle.
// `jointRadius` may be null (gap |v|). No allocation.
std::array<float, 2> LegEgocentricWeights(const EgocentricCoordinates& coordinates,
                                          const std::array<float, kEgocentricJointCount>* jointRadius,
                                          float sourceHeight, const LegContactGateOptions& options);

// The smallest source gap (metres) of the leg's ankle to an element other than the other leg's
// shank (a foot reaching for the other knee, the trunk or a hand), and of the other ankle to this
// leg's thigh (the knee that foot reaches).
float LegReachSourceGap(const EgocentricCoordinates& coordinates,
                        const std::array<float, kEgocentricJointCount>* jointRadius, int leg);

// The smallest such source gap of the leg's knee and ankle (metres): what the weight is built on
// (also the eval's "leg in contact" test).
float LegSourceGap(const EgocentricCoordinates& coordinates,
                   const std::array<float, kEgocentricJointCount>* jointRadius, int leg);
// What lets go of a leg's planted foot (foot_planting.h, PlantFeet::holdWeight): the smallest
// source gap of the leg's own ankle to any element, and of every other limb's end (the hands, the
// other ankle) to the leg's thigh and shank. Its knee alone near another element (knees together,
// CMU 05_03) does not count: holding that foot keeps the knee's contact within the hip's swing,
// and letting it go slid the feet twice the baseline's. A hand or foot resting on the leg does:
// that effector was solved against the leg where it stands (a foot on the standing knee).
float LegHoldSourceGap(const EgocentricCoordinates& coordinates,
                       const std::array<float, kEgocentricJointCount>* jointRadius, int leg);
// Per leg, 1 - smoothstep of that gap over the gate's band.
std::array<float, 2> LegHoldContactWeights(const EgocentricCoordinates& coordinates,
                                           const std::array<float, kEgocentricJointCount>* jointRadius,
                                           float sourceHeight, const LegContactGateOptions& options);

}  // namespace egomap
