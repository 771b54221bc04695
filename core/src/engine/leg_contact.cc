// Legs away from contact follow the base retarget (leg_contact.h, docs/choices.md).
#include "engine/leg_contact.h"

#include <algorithm>

#include "egomap/math.h"

namespace egomap {

namespace {

// The smallest source gap of egocentric joints [first, last) to a valid element.
float SourceGap(const EgocentricCoordinates& coordinates,
                const std::array<float, kEgocentricJointCount>* jointRadius, int first, int last) {
  float nearest = 3.4e38f;
  for (int j = first; j < last; ++j) {
    const float radius = jointRadius != nullptr ? (*jointRadius)[j] : 0.0f;
    for (int e = 0; e < kSurfaceElementCount; ++e) {
      if (!coordinates.entries[j][e].valid) continue;
      const float gap = glm::length(coordinates.debug[j][e].displacementWorld) - radius;
      if (gap < nearest) nearest = gap;
    }
  }
  return nearest;
}

}  // namespace

// Egocentric joint order: per limb mid, end; the legs are limbs 2 and 3.
float LegReachSourceGap(const EgocentricCoordinates& coordinates,
                        const std::array<float, kEgocentricJointCount>* jointRadius, int leg) {
  const int ankle = 5 + 2 * leg;
  const int otherShank =
      CapsuleElementId(leg == 0 ? LimbSegment::kRightLowerLeg : LimbSegment::kLeftLowerLeg);
  const float radius = jointRadius != nullptr ? (*jointRadius)[ankle] : 0.0f;
  float nearest = 3.4e38f;
  for (int e = 0; e < kSurfaceElementCount; ++e) {
    if (e == otherShank || !coordinates.entries[ankle][e].valid) continue;
    nearest = std::min(nearest, glm::length(coordinates.debug[ankle][e].displacementWorld) - radius);
  }
  // The other foot reaching for this leg's thigh (a foot on the standing knee).
  const int otherAnkle = 5 + 2 * (1 - leg);
  const int thigh = CapsuleElementId(leg == 0 ? LimbSegment::kLeftUpperLeg : LimbSegment::kRightUpperLeg);
  if (coordinates.entries[otherAnkle][thigh].valid)
    nearest = std::min(nearest, glm::length(coordinates.debug[otherAnkle][thigh].displacementWorld) -
                                    (jointRadius != nullptr ? (*jointRadius)[otherAnkle] : 0.0f));
  return nearest;
}

float LegSourceGap(const EgocentricCoordinates& coordinates,
                   const std::array<float, kEgocentricJointCount>* jointRadius, int leg) {
  return SourceGap(coordinates, jointRadius, 4 + 2 * leg, 6 + 2 * leg);
}

std::array<float, 2> LegEgocentricWeights(const EgocentricCoordinates& coordinates,
                                          const std::array<float, kEgocentricJointCount>* jointRadius,
                                          float sourceHeight, const LegContactGateOptions& options) {
  std::array<float, 2> weight{};
  for (int leg = 0; leg < 2; ++leg) {
    const float gap = LegSourceGap(coordinates, jointRadius, leg);
    weight[leg] = 1.0f - Smoothstep(options.fullContactGap * sourceHeight,
                                    options.noContactGap * sourceHeight, gap);
    const float reach = LegReachSourceGap(coordinates, jointRadius, leg);
    weight[leg] = std::max(weight[leg], 1.0f - Smoothstep(options.reachFullContactGap * sourceHeight,
                                                          options.reachNoContactGap * sourceHeight, reach));
  }
  return weight;
}

float LegHoldSourceGap(const EgocentricCoordinates& coordinates,
                       const std::array<float, kEgocentricJointCount>* jointRadius, int leg) {
  // The leg's own ankle against every element.
  float nearest = SourceGap(coordinates, jointRadius, 5 + 2 * leg, 6 + 2 * leg);
  // Every other limb's end (the hands, the other ankle) against this leg's thigh and shank.
  const int capsules[2] = {
      CapsuleElementId(leg == 0 ? LimbSegment::kLeftUpperLeg : LimbSegment::kRightUpperLeg),
      CapsuleElementId(leg == 0 ? LimbSegment::kLeftLowerLeg : LimbSegment::kRightLowerLeg)};
  for (int j = 1; j < kEgocentricJointCount; j += 2) {
    if (j == 5 + 2 * leg) continue;
    const float radius = jointRadius != nullptr ? (*jointRadius)[j] : 0.0f;
    for (int e : capsules) {
      if (!coordinates.entries[j][e].valid) continue;
      nearest = std::min(nearest, glm::length(coordinates.debug[j][e].displacementWorld) - radius);
    }
  }
  return nearest;
}

std::array<float, 2> LegHoldContactWeights(const EgocentricCoordinates& coordinates,
                                           const std::array<float, kEgocentricJointCount>* jointRadius,
                                           float sourceHeight, const LegContactGateOptions& options) {
  std::array<float, 2> weight{};
  for (int leg = 0; leg < 2; ++leg)
    weight[leg] = 1.0f - Smoothstep(options.fullContactGap * sourceHeight, options.noContactGap * sourceHeight,
                                    LegHoldSourceGap(coordinates, jointRadius, leg));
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
