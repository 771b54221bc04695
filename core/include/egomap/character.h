// A character ready for retargeting: skeleton, humanoid map, rest pose, canonical bone frames and
// body surface calibration.
//
// Canonical frame (docs/choices.md): for each canonical bone, a rotation that at rest has +Y along
// the bone's primary direction (toward its canonical child; hands/feet/toes/head take their
// parent segment's direction) and +Z toward the body's forward. It turns with the bone:
//   canonicalWorld(b) = jointRotationWorld(b) * jointToCanonical[b].
// Two characters in the same canonical pose have their limbs pointing the same way, whatever
// their rest poses (T or A) and joint axes: rotation transfer and egocentric frames use it.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "egomap/asset.h"
#include "egomap/body_surface.h"
#include "egomap/humanoid.h"
#include "egomap/measurements.h"
#include "egomap/skeleton.h"

namespace egomap {

// A character before its body surface: the mapped skeleton, the rest frames, the floor and the
// sizes. The calibration (METHOD.md section 2) is a stage on it and the skin; BuildCharacter
// makes the whole Character from the two.
struct CharacterRig {
  std::string name;
  Skeleton skeleton;
  HumanoidMap humanoid;               // as mapped (optional bones may be -1)
  std::array<int, kHumanBoneCount> resolvedJoint;  // optional bones resolved to a present joint
  std::vector<Transform> restLocal;   // rest used for retargeting: bind pose when skinned
  std::vector<glm::mat4> restGlobal;
  std::array<glm::quat, kHumanBoneCount> jointToCanonical;
  HumanoidPose restPose;              // canonical pose at rest
  glm::vec3 forwardWorld{0, 0, 1};    // body facing at rest
  glm::vec3 upWorld{0, 1, 0};
  float height = 0.0f;      // standing height, metres
  float hipsHeight = 0.0f;  // rest hips above the floor
  float floorY = 0.0f;
  // True when floorY is the skin's lowest point at rest; false when it is guessed from the joints
  // (a skeleton-only BVH: the lowest foot joint, or 0), and so is the sole under it.
  bool floorFromSkin = false;
  // Length of each required-bone segment from its RequiredParent (0 for hips), at rest.
  std::array<float, kHumanBoneCount> segmentLength;
};

// A rig with its calibrated body surface: what the Retargeter takes.
struct Character : CharacterRig {
  BodySurfaceCalibration surface;
};

struct CharacterOptions {
  std::string name;
  const UserMapping* mapping = nullptr;
  const BodyMeasurements* measurements = nullptr;     // skeleton-only inputs
  const BodySurfaceCalibration* calibration = nullptr;  // overrides everything
  // A performer's touched surface points (rltonoli format, measurements.h): the bones estimate
  // with the measured radii and points; before the skin, after `calibration`.
  const SurfacePoints* surfacePoints = nullptr;
  bool useBindPose = true;  // rest = bind pose of the skin when there is one
  // Skin calibration: move the trunk/head vertices until the crude mesh's faces lie on the skin
  // (FitTrunkFacesToSkin). Off by default: measured better on the skin of untuned bodies, but it
  // breaks the agreement with bone-estimated (BVH) sources and the scale tolerance of the
  // invariants (docs/choices.md "Faces on the skin").
  bool fitTrunkFaces = false;
};

// Maps the humanoid and computes the rest frames, floor and sizes: everything but the surface.
Expected<CharacterRig> BuildCharacterRig(const Asset& asset, const CharacterOptions& options = {});
// BuildCharacterRig, then the calibration (file > surface points > skin > measurements > bone
// lengths).
Expected<Character> BuildCharacter(const Asset& asset, const CharacterOptions& options = {});

// Fills `out` from world matrices of every skeleton joint. No allocation.
void ComputeHumanoidPose(const CharacterRig& character, Span<const glm::mat4> globalWorld,
                         HumanoidPose* out);

}  // namespace egomap
