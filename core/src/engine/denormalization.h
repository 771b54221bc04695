// Denormalisation of the source's egocentric coordinates on the target (METHOD.md section 4): the
// joints' target positions and orientations, blended over the surface elements.
#pragma once
#include <array>
#include <cstdint>

#include "egomap/body_surface.h"
#include "egomap/humanoid.h"
#include "egomap/math.h"
#include "egomap/status.h"
#include "engine/egocentric_coordinates.h"

namespace egomap {

// Target positions and orientations of the 8 joints (METHOD.md section 4).
struct EgocentricTargets {
  std::array<glm::vec3, kEgocentricJointCount> positionWorld{};  // p'_J = sum lambda-hat p'_e
  std::array<glm::quat, kEgocentricJointCount>
      rotationWorld{};                                       // canonical frame, blended q'_e beta
  std::array<float, kEgocentricJointCount> maxImportance{};  // max raw lambda (Appendix C gamma)
  std::array<int, kEgocentricJointCount> usedCount{};        // entries that contributed
  // Per entry (debug): x' on the target, p'_e, q'_e beta and the lambda-hat used (0 if unused).
  std::array<std::array<glm::vec3, kSurfaceElementCount>, kEgocentricJointCount>
      referencePointWorld;
  std::array<std::array<glm::vec3, kSurfaceElementCount>, kEgocentricJointCount>
      candidatePositionWorld;
  std::array<std::array<glm::quat, kSurfaceElementCount>, kEgocentricJointCount>
      candidateRotationWorld;
  std::array<std::array<float, kSurfaceElementCount>, kEgocentricJointCount> normalizedImportance;
  // R'_e v-hat = v' / tau' per entry, kept for DenormalizeEgocentricCoordinates::reuseTrunkEntries.
  std::array<std::array<glm::vec3, kSurfaceElementCount>, kEgocentricJointCount>
      displacementPerScaleWorld;
  // A capsule entry's radial direction in its axis frame (from the source's phi, theta), kept for
  // reuseTrunkEntries, which then skips its sincos: [joint][LimbSegment].
  std::array<std::array<glm::vec3, kLimbSegmentCount>, kEgocentricJointCount> capsuleRadialLocal;
  // The elements whose entries took part, in order, before the blend's own checks, kept for
  // reuseTrunkEntries, which then does not test the others again: [joint][0, collectedCount).
  std::array<std::array<uint8_t, kSurfaceElementCount>, kEgocentricJointCount> collectedElements;
  std::array<int, kEgocentricJointCount> collectedCount{};
};

// x' = e'(x-hat) on a posed surface: barycentric on a triangle; on a capsule t along the axis,
// angles in SegmentFrameWorld, at the capsule radius (METHOD.md section 4).
glm::vec3 DenormalizeReferencePoint(const PosedSurface& surface, int element,
                                    const glm::vec3& referenceNormalized);
// tau' = sum |s'_k| C_k on `pose` (and `surface` for a capsule's partial axis segment).
float KinematicPathScale(const HumanoidPose& pose, const PosedSurface& surface, int joint,
                         int element, const EgocentricCoordinate& coordinate);
// Radius of the limb at egocentric joint j, from the capsule radii (LimbSegment order): an end
// joint (wrist, ankle) is the end of the lower capsule; a mid joint (elbow, knee) is where both
// capsules meet, the larger one encloses it.
float EgocentricJointRadius(const std::array<float, kLimbSegmentCount>& capsuleRadius, int joint);
// Bone lengths of a pose, per bone: the distance to its RequiredParent (0 for the hips).
std::array<float, kHumanBoneCount> BoneLengths(const HumanoidPose& pose);

// Weighted average of rotations (Markley: principal eigenvector of sum w q q^T, found by power
// iteration from the hemisphere-aligned weighted sum). Zero weights are ignored; returns identity
// when every weight is 0.
glm::quat WeightedQuaternionAverage(const glm::quat* rotations, const float* weights, int count);

// Stage: denormalises source coordinates on the target (`pose`: the target in its base-retargeted
// pose, `surface`: the target surface posed with it). Entries whose target triangle is degenerate
// are dropped and lambda-hat renormalised; a joint with no usable entry keeps its `pose` values.
// No heap allocation in Run.
struct DenormalizeEgocentricCoordinates {
  const HumanoidPose* pose = nullptr;
  const PosedSurface* surface = nullptr;
  const EgocentricCoordinates* coordinates = nullptr;
  EgocentricTargets* output = nullptr;
  // Optional surface-gap mapping (docs/choices.md "Surface gap"): with all three set, the part of
  // |v| outside the joint's own limb (the gap between the two surfaces) is what tau'/tau scales,
  // and the limb radius is the target's: p'_e = x' + (r'_J + (|v| - r_J) tau'/tau) v'/|v'|.
  // Null: the plain METHOD.md section 4 formula v' = tau' R'_e v-hat.
  const std::array<float, kEgocentricJointCount>* sourceJointRadius = nullptr;
  const std::array<float, kEgocentricJointCount>* targetJointRadius = nullptr;
  // Optional, with the surface gap: the source's and the target's hands and feet. An end joint's
  // r_J and r'_J are then, per entry, each effector's extent toward the element in the direction
  // beta^-1 v-hat of its own frame (the same on both: the target hand turns by q'_e beta), so the
  // touching point, not the wrist, lands where the coordinates say; where the source hand crosses
  // the element, the wrist sphere's gap is a floor (docs/choices.md "Hands and feet on the skin").
  const std::array<EffectorShape, kEffectorCount>* sourceEffector = nullptr;
  const std::array<EffectorShape, kEffectorCount>* targetEffector = nullptr;
  // Source bone lengths (segment from RequiredParent) in the frame's source pose, for tau of the
  // source (BoneLengths; they vary where a segment spans a non-canonical joint).
  const std::array<float, kHumanBoneCount>* sourceBoneLength = nullptr;
  // For a caller that runs the stage again into the same `output` with the same `coordinates` on
  // a surface whose trunk triangles are bit for bit unchanged (the Retargeter's second pass, which
  // moves limbs only): the trunk entries' x', R'_e v-hat and q'_e beta are taken from `output`
  // and only the scale (tau') is recomputed, the capsule entries' radial directions are the
  // previous run's (capsuleRadialLocal), and the entries left out (the same as in the previous
  // run, collectedElements) are not tested again and keep their zeros. Same results as a full run under that condition (and the same
  // midJointRotations in both runs).
  bool reuseTrunkEntries = false;
  // False: the mid joints' (elbows, knees) rotations are not blended, only their positions; their
  // rotationWorld is the pose's and their candidateRotationWorld the identity. For a caller that
  // only reads the end joints' rotations (the Retargeter's IK, METHOD.md section 6).
  bool midJointRotations = true;
  // Optional: ComputeTriangleTests(*surface), when the caller has it already; null: tested here.
  const TriangleTests* triangleTests = nullptr;
  // Optional: SegmentFramesWorld(*surface), when the caller has it already (several stages read
  // the same posed surface); null: computed here.
  const std::array<glm::quat, kLimbSegmentCount>* segmentFrames = nullptr;

  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

}  // namespace egomap
