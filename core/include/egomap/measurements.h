// Body measurements: the appendix Table 1 quantities plus optional proportions (metres).
#pragma once
#include <array>
#include <string>

#include <glm/vec3.hpp>

#include "egomap/status.h"

namespace egomap {

struct BodyMeasurements {
  // Required (appendix E, Table 1).
  float height = 1.75f;          // H: floor to top of head
  float armLength = 0.58f;       // AL: shoulder (upperArm joint) to wrist
  float upperArmRadius = 0.045f; // UAR
  float lowerArmRadius = 0.035f; // LAR
  float legLength = 0.84f;       // LL: hip (upperLeg joint) to ankle
  float upperLegRadius = 0.075f; // ULR
  float lowerLegRadius = 0.05f;  // LLR
  float bellyThickness = 0.22f;  // BT: front-to-back depth of the belly
  // Optional; 0 = derive from height with documented human ratios (docs/measurements.md).
  float shoulderWidth = 0.0f;  // distance between the two upperArm joints
  float hipWidth = 0.0f;       // distance between the two upperLeg joints
  float headSize = 0.0f;       // chin to top of head
  float neckLength = 0.0f;     // neck joint to head joint
  float torsoLength = 0.0f;    // hips joint to neck joint
  float handLength = 0.0f;     // wrist to fingertip
  float footLength = 0.0f;     // heel to toe tip
  float bellyWidth = 0.0f;     // side-to-side width of the belly
  float chestThickness = 0.0f; // front-to-back depth of the chest
};

// Parses {"height": 1.2, "armLength": 0.38, ...}. Unknown keys, missing required keys, non-numbers,
// non-positive or impossible values are errors naming the key.
Expected<BodyMeasurements> ParseMeasurementsJson(const std::string& json);
std::string WriteMeasurementsJson(const BodyMeasurements& m);
// Every optional field filled with its documented default; fails on impossible values.
Expected<BodyMeasurements> CompleteMeasurements(const BodyMeasurements& m);

// A mocap performer's touched body-surface points in the rltonoli calibration format: 31 lines in
// a fixed order, each a point (a row-major 4x4 matrix, relative to its joint's global transform,
// in the BVH's units) or a limb radius (same units); every point sits a hand's thickness off the
// skin, toward the touching hand. Read by io.h ParseSurfacePoints; BuildCharacter takes it as
// CharacterOptions::surfacePoints (a source calibration).
constexpr int kSurfacePointCount = 31;
struct SurfacePoint {
  std::string name;      // "chestRight", ..., "loinUp" (the file's fixed order)
  std::string joint;     // the source joint it rides on ("Head", "Spine3", ...)
  bool limb = false;     // a capsule radius, not a point
  glm::vec3 offsetJoint{0.0f};  // point: offset in the joint's frame, file units
  float radius = 0.0f;   // limb: radius, file units
};
struct SurfacePoints {
  std::array<SurfacePoint, kSurfacePointCount> entries;
};

}  // namespace egomap
