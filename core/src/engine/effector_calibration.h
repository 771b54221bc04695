// Calibration of the hands and feet as elements of their own (docs/body-surface.md "Hands and
// feet"): fitted to the skin they own, or estimated from measurements / bones. Internal to the
// calibration.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "egomap/body_surface.h"
#include "egomap/character.h"
#include "egomap/measurements.h"

namespace egomap::internal {

struct OwnedPoint {
  glm::vec3 positionWorld;
  int owner;  // HumanBone index, -1 when the joint is outside the humanoid
};

// Estimated shapes: a palm-and-fingers ellipsoid of the hand length (measurements, else a human
// ratio of the height) with the wrist ring; the foot's ellipsoid from the heel to the toe tip over
// the sole, with the ankle ring.
std::array<EffectorShape, kEffectorCount> EstimateEffectors(const CharacterRig& c,
                                                            const BodyMeasurements& m);

// From the skin vertices each effector's bones own (hand and fingers; foot and toes) and the
// limb's skin next to the end joint. Where too few vertices are near the joint (a hand with 3
// vertices, bone-only hands, a skin far from its bones) the estimate is used and a warning added.
std::array<EffectorShape, kEffectorCount> FitEffectorsToSkin(const CharacterRig& c,
                                                             const std::vector<OwnedPoint>& skin,
                                                             const BodyMeasurements& estimate,
                                                             std::vector<std::string>* warnings);

}  // namespace egomap::internal
