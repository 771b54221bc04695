// Trunk clearance of the upper arms (our extension of the method, docs/choices.md "Trunk
// clearance"). The paper's egocentric planes keep limb segments in order with each other; nothing
// keeps a limb out of the trunk. On a character whose arms are thick for its chest (the appendix
// child) the outer half of an upper arm folded across the chest then sinks into it. For each arm,
// the planes of the trunk triangles nearest the source upper arm's midpoint (a soft-min blend, so
// it is continuous) give a plane; on the target the midpoint's sphere must stay outside that plane
// where the source's was outside, and sink no deeper than the source's depth scaled by the height
// ratio where it was not; the elbow's sphere likewise. The midpoint is halfway to the elbow, so
// both are half-spaces on the elbow with the same normal (their max is the bound); the retargeter
// moves the egocentric elbow target onto it before the limb IK. No allocation.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "engine/egocentric_coordinates.h"
#include "egomap/status.h"

namespace egomap {

// Width of the soft-min blend of the nearest triangles' planes, as a share of the source height.
constexpr float kTrunkPlaneBlend = 0.01f;

struct TrunkClearance {
  bool active = false;     // false: the source arm is far from the trunk, or no triangle
  int triangle = -1;       // trunk triangle nearest the source upper arm's midpoint
  float sourceGap = 0.0f;  // midpoint's signed distance to the blended plane minus the arm radius
  float sourceElbowGap = 0.0f;              // the same for the elbow (the upper arm's end cap)
  glm::vec3 normalWorld{0.0f, 1.0f, 0.0f};  // the blended plane's outward normal on the target
  float elbowBound = 0.0f;                  // on the target: normalWorld . elbowWorld >= elbowBound
  // The bound handed to the limb IK's preferred swivel (LimbIkProblem::midPreferenceBound):
  // elbowBound, relaxed toward one no elbow can violate as the other forearm comes within the
  // activation gap of this arm, even without the exemption below (turning that elbow's swivel
  // out of the chest swapped crossed forearms).
  float preferenceBound = 0.0f;
  // The other forearm (or hand) rests on or crosses this arm, upper or lower segment, in the
  // source (its gap below half the activation gap): the arm is left where the egocentric mapping
  // puts it, so that the contact and the crossed forearms' order are kept.
  bool carriesOtherHand = false;
  // 1: the full bound; 0: none (inactive); in between the bound relaxes continuously toward one
  // no elbow can violate, so nothing jumps as the arm or the other hand comes and goes.
  float weight = 0.0f;
};

struct TrunkClearances {
  std::array<TrunkClearance, 2> arms;  // Limb::kLeftArm, Limb::kRightArm
};

struct ComputeTrunkClearance {
  const PosedSurface* sourceSurface = nullptr;
  const PosedSurface* targetSurface = nullptr;  // posed with the base-retargeted target
  float sourceHeight = 0.0f;
  float targetHeight = 0.0f;
  // Active only where the source midpoint's gap is within +- this share of the source height:
  // far from the body (or far behind the plane) a triangle's plane says nothing about the trunk.
  float activationGap = 0.05f;
  TrunkClearances* output = nullptr;
  // An arm the other forearm (or hand) rests on or crosses in the source is left where the
  // egocentric mapping puts it (weight 0): moving it takes the contact away from under that hand.
  // The Retargeter turns this off when contact anchoring keeps the hand on the arm wherever the
  // arm goes (docs/choices.md "Contact anchoring"). carriesOtherHand is reported either way.
  bool exemptArmsTheOtherForearmTouches = true;
  // Optional: ComputeTriangleTests of each surface, when the caller has them; null: tested here.
  const TriangleTests* sourceTriangleTests = nullptr;
  const TriangleTests* targetTriangleTests = nullptr;

  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

}  // namespace egomap
