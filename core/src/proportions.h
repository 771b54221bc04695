// Default human proportions shared by measurement completion and the character generator
// (docs/measurements.md lists them with their sources).
#pragma once

namespace egomap::proportions {

// Ratios of the height for the optional measurements.
constexpr float kShoulderWidth = 0.21f;  // between the two upperArm joints
constexpr float kHipWidth = 0.10f;       // between the two upperLeg joints
constexpr float kHeadSize = 0.13f;       // chin to top of head
constexpr float kNeckLength = 0.05f;     // neck joint to head joint
constexpr float kHandLength = 0.108f;    // wrist to fingertip
constexpr float kFootLength = 0.152f;    // heel to toe tip
constexpr float kBellyWidth = 0.16f;     // at least; and at least 1.15 * bellyThickness
constexpr float kBellyWidthPerThickness = 1.15f;
constexpr float kChestThickness = 0.12f;
// Fixed construction ratios (not measurements).
constexpr float kAnkleHeight = 0.039f;        // ankle (foot joint) above the floor, of height
constexpr float kHipsAboveLegs = 0.02f;       // hips joint above the upperLeg joints, of height
constexpr float kHeadJointBelowTop = 0.85f;   // head joint below the top of the head, of headSize
constexpr float kUpperArmFraction = 0.54f;    // shoulder-elbow share of armLength
constexpr float kUpperLegFraction = 0.50f;    // hip-knee share of legLength
constexpr float kShoulderBelowNeck = 0.025f;  // upperArm joints below the neck joint, of height
// Spine joints along the torso (hips joint = 0, neck joint = 1). The navel is at the spine joint.
constexpr float kSpineAt = 0.2f;
constexpr float kChestAt = 0.45f;
constexpr float kUpperChestAt = 0.7f;

}  // namespace egomap::proportions
