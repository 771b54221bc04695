// Legs away from contact follow the base retarget (leg_contact.h, docs/choices.md).
#include "engine/leg_contact.h"

#include <algorithm>

#include "egomap/math.h"

namespace egomap {

float LegSourceGap(const EgocentricCoordinates& coordinates,
                   const std::array<float, kEgocentricJointCount>* jointRadius, int leg) {
  float nearest = 3.4e38f;
  // Egocentric joint order: per limb mid, end; the legs are limbs 2 and 3.
  for (int j = 4 + 2 * leg; j < 6 + 2 * leg; ++j) {
    const float radius = jointRadius != nullptr ? (*jointRadius)[j] : 0.0f;
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      if (!coordinates.entries[j][e].valid) continue;
      const float gap = glm::length(coordinates.debug[j][e].displacementWorld) - radius;
      if (gap < nearest) nearest = gap;
    }
  }
  return nearest;
}

std::array<float, 2> LegEgocentricWeights(const EgocentricCoordinates& coordinates,
                                          const std::array<float, kEgocentricJointCount>* jointRadius,
                                          float sourceHeight, const LegContactGateOptions& options) {
  std::array<float, 2> weight{};
  for (int leg = 0; leg < 2; ++leg) {
    const float gap = LegSourceGap(coordinates, jointRadius, leg);
    weight[leg] = 1.0f - Smoothstep(options.fullContactGap * sourceHeight,
                                    options.noContactGap * sourceHeight, gap);
  }
  return weight;
}

std::array<float, 2> StepLegGate(const std::array<float, 2>& wanted, float frameSeconds,
                                 const LegContactGateOptions& options, LegGateState* state) {
  if (!state->have || !(options.rampSeconds > 0.0f)) {
    state->weight = wanted;
    state->have = true;
    return wanted;
  }
  const float step = frameSeconds / options.rampSeconds;
  for (int leg = 0; leg < 2; ++leg) {
    const float w = state->weight[leg];
    state->weight[leg] = w + std::max(-step, std::min(step, wanted[leg] - w));
  }
  return state->weight;
}

}  // namespace egomap
