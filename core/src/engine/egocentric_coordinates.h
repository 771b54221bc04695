// Egocentric coordinates of the 8 limb joints against the body surface approximation
// (METHOD.md section 3, Appendix A importance, Appendix D storage), computed on the source per
// frame; their denormalisation on the target is denormalization.h.
// Decisions are written down in docs/egocentric-coordinates.md.
#pragma once
#include <array>
#include <cstdint>
#include <string>

#include "egomap/body_surface.h"
#include "egomap/humanoid.h"
#include "egomap/math.h"
#include "egomap/status.h"

namespace egomap {

// Longest kinematic path in segments: a foot to the forearm capsule of the opposite arm, i.e. the
// partial axis segment of the forearm capsule, then lowerArm-upperArm-chest-spine-hips-upperLeg-
// lowerLeg-foot (7 bone segments): 1 + 7 = 8. Asserted by a test over the whole table.
constexpr int kMaxKinematicPath = 8;

// The kinematic path of one (joint, element) pair (METHOD.md section 3.5), over canonical bones and
// RequiredParent only, so it is identical on every character. Its bone segments join consecutive
// canonical bone positions bones[i], bones[i + 1]; a capsule's path first has the partial axis
// segment from the closest axis point to the capsule start (docs/egocentric-coordinates.md).
struct KinematicPath {
  int length = 0;                    // n, the number of segments (0 for invalid pairs)
  bool startsOnCapsuleAxis = false;  // segment 0 is the partial capsule axis segment
  int boneCount = 0;                 // bones on the chain: anchor ... joint bone
  std::array<HumanBone, kMaxKinematicPath + 1> bones{};
  // For bone segment i (bones[i] - bones[i + 1]): the one of the two bones whose RequiredParent
  // is the other, so the segment is that bone's segment from its parent.
  std::array<HumanBone, kMaxKinematicPath> segmentChild{};
};

// The path from anchor bone `anchor` (triangle anchor, or a capsule's start bone) to `jointBone`,
// up to the lowest common ancestor and down. An optional anchor is replaced by its nearest required
// ancestor. `capsuleAxis` prepends the partial capsule axis segment.
KinematicPath BuildKinematicPath(HumanBone anchor, HumanBone jointBone, bool capsuleAxis);
// Precomputed table (built once at first use): the path of joint j to surface element e; length 0
// for the joint's own limb capsules.
const KinematicPath& GetKinematicPath(int joint, int element);
// True when element e is a reference for joint j: every trunk triangle and the capsules of the
// three other limbs (degenerate triangles are further skipped per pose).
bool IsElementOfJoint(int joint, int element);

// One joint x one surface element (Appendix D: 1 + 3 + 3 + 4 + n + 2 = 13 + n scalars).
struct EgocentricCoordinate {
  float importance = 0.0f;  // lambda = lambda_p * lambda_perp (raw, Appendix A)
  // x-hat. Triangle: barycentrics (u, v, w) with x = u a + v b + w c. Capsule: (t, phi, theta) with
  // t in [0,1] the axial fraction of the closest axis point, phi the angle around the axis in
  // SegmentFrameWorld (0 = +Z, pi/2 = +X) and theta the elevation toward the axis (0 on the
  // cylinder, +-pi/2 at the poles of the caps).
  glm::vec3 referenceNormalized{0.0f};
  glm::vec3 displacementNormalized{0.0f};             // v-hat = R_e^-1 v / tau
  glm::quat orientationDeviation{1.0f, 0, 0, 0};      // beta = q_e^-1 q_J
  std::array<float, kMaxKinematicPath> pathCosine{};  // C_k = |cos alpha_k|, k < pathLength
  uint8_t pathLength = 0;                             // n (implied by the ids: not stored data)
  bool valid = false;   // false: own-limb capsule, degenerate triangle
  int16_t element = 0;  // surface element id
  int16_t joint = 0;    // egocentric joint 0..7
};

// Appendix D scalar count of one entry: 13 + n (0 for an invalid entry).
int StorageScalarCount(const EgocentricCoordinate& coordinate);

// Source-side values kept for debugging and tests, not part of the Appendix D storage.
struct EgocentricCoordinateDebug {
  glm::vec3 referencePointWorld{0.0f};  // x
  glm::vec3 displacementWorld{0.0f};    // v = p - x
  glm::vec3 normalWorld{0.0f};          // n at x
  float cosAlpha = 0.0f;                // cos of the angle between n and v (1 if v = 0)
  float kinematicPathScale = 0.0f;      // tau
  // The limb's extent from the joint toward the element that the proximity took off |v|: the
  // jointRadius, or for a hand / foot with a shape the effector's extent (0 without either).
  float limbExtent = 0.0f;
};

struct EgocentricCoordinates {
  std::array<std::array<EgocentricCoordinate, kSurfaceElementCount>, kEgocentricJointCount> entries;
  std::array<float, kEgocentricJointCount> importanceSum{};  // sum of lambda over valid entries
  std::array<float, kEgocentricJointCount> maxImportance{};  // max lambda (Appendix C's gamma)
  std::array<int, kEgocentricJointCount> validCount{};
  // ComputeEgocentricCoordinates::importanceCutoff the entries were computed with: a valid entry
  // whose importance is below it times the joint's importanceSum has no v-hat, beta and C (zero,
  // identity, zero), and the denormalisation leaves it out; those below twice it fade in.
  float importanceCutoff = 0.0f;
  std::array<std::array<EgocentricCoordinateDebug, kSurfaceElementCount>, kEgocentricJointCount>
      debug;
};

// Total Appendix D scalar count of a pose: the sum of 13 + n over the valid entries.
int StorageScalarCount(const EgocentricCoordinates& coordinates);
// lambda-hat of an entry: lambda / sum of lambda over the joint's valid entries (0 if invalid).
float NormalizedImportance(const EgocentricCoordinates& coordinates, int joint, int element);

// Appendix A, eq. (1): lambda_p = 1/epsilon if |v| <= epsilon, else 1/|v|.
float ProximityImportance(float displacementLength, float epsilon);
// The proximity length of a hand or foot read by its extent, sqrt(g^2 + (k r_J)^2) with g its
// extent gap max(0, |v| - r_J,e), r_J the wrist / ankle radius and k kEffectorProximitySoftening.
// The extent's gap reaches 0 where the fingers' support plane meets an element (a knee 16 cm from
// the wrist), and 1/g then hands that element the blend within a frame or two; softened, its
// importance grows at most to 1/(k r_J) and evenly (docs/choices.md "The proximity by the extent").
inline constexpr float kEffectorProximitySoftening = 0.1f;
float EffectorProximityLength(float extentGap, float limbRadius);
// Appendix A, eq. (2) with the floor choice: lambda_perp = epsilon if cos(alpha) <= epsilon,
// else cos(alpha) (the printed cos(epsilon) would reward surfaces facing away; METHOD.md 3.3).
float OrthogonalityImportance(float cosAlpha, float epsilon);

// A triangle element is degenerate (skipped) when its area or normal vanish.
bool IsDegenerateTriangle(const SurfaceTriangle& triangle);
// The per-pose triangle tests of the egocentric stages, for a caller that runs several stages on
// one posed surface (the Retargeter): computed once, handed to each.
struct TriangleTests {
  std::array<bool, kTrunkTriangleCount> degenerate{};  // IsDegenerateTriangle
  // IsZeroAreaTriangle of the vertices, where not degenerate (false where degenerate).
  std::array<bool, kTrunkTriangleCount> zeroArea{};
};
TriangleTests ComputeTriangleTests(const PosedSurface& surface);
// The rotation R_e of element e in a posed surface. Triangle: its frameWorld (PoseBodySurface:
// +Y along the median from a to the middle of bc, +Z the normal, mirror-covariant); capsule:
// SegmentFrameWorld (egocentric_planes.h), its frameWorld with +Y exactly along start->end.
glm::quat ElementFrameWorld(const PosedSurface& surface, int element);

// The effector of an end joint with a calibrated shape (hand, foot), or null (shared by the
// coordinates and the denormalisation).
const EffectorShape* JointEffector(const std::array<EffectorShape, kEffectorCount>* effector,
                                   int joint);

// Stage: egocentric coordinates of the 8 joints of `pose` against `surface` (posed with `pose`).
// No heap allocation in Run.
struct ComputeEgocentricCoordinates {
  const HumanoidPose* pose = nullptr;
  const PosedSurface* surface = nullptr;
  float epsilon = 1e-3f;  // Appendix A epsilon, metres (and cosine floor)
  EgocentricCoordinates* output = nullptr;
  // Optional limb radius at each joint (EgocentricJointRadius): the proximity of Appendix A eq. (1)
  // then takes the gap |v| - r_J between the limb's surface and the element, so the element the
  // hand touches dominates (docs/choices.md "Surface gap"). Null: |v| of the joint centre.
  const std::array<float, kEgocentricJointCount>* jointRadius = nullptr;
  // Optional, with jointRadius: the hands' and feet's shapes (BodySurfaceCalibration::effector).
  // An end joint's limb radius is then, per element, the effector's extent toward it
  // (EffectorExtent: the palm, the fingertips, the heel; docs/choices.md "Effector extent").
  const std::array<EffectorShape, kEffectorCount>* effector = nullptr;
  // Optional: ComputeTriangleTests(*surface), when the caller has it already; null: tested here.
  const TriangleTests* triangleTests = nullptr;
  // Optional: SegmentFramesWorld(*surface), when the caller has it already (several stages read
  // the same posed surface); null: computed here.
  const std::array<glm::quat, kLimbSegmentCount>* segmentFrames = nullptr;
  // Entries whose importance is below this share of the joint's importance sum are negligible
  // in the blend (over half of a joint's entries are triangles facing away from it, 1e-5 of the
  // weight each): their kinematic path is not walked and the denormalisation leaves them out,
  // fading in those below twice the cutoff (docs/choices.md "Importance cutoff"). 0 (the
  // default) keeps every entry, as METHOD.md sections 3 and 4 write it.
  float importanceCutoff = 0.0f;

  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

// Bits shared by the coordinates and the denormalisation stages.
namespace egocentric_internal {
// Smallest kinematic path scale tau (metres) used in a division.
constexpr float kMinPathScale = 1e-6f;
// Lengths below this are treated as zero in divisions (metres).
constexpr float kTinyLength = 1e-12f;
// |v| <= kOnSurfaceFraction * epsilon is "the joint on the surface": alpha is float noise there
// (about 1e-7 m at 1 m from the origin), so lambda_perp = 1 and C_k = 1.
constexpr float kOnSurfaceFraction = 0.01f;
// Validation helpers: append "name.field[i] is ..." messages to `errors`.
void ValidatePose(const HumanoidPose& pose, const char* name, std::string* errors);
void ValidateSurface(const PosedSurface& surface, const char* name, std::string* errors);
}  // namespace egocentric_internal

}  // namespace egomap
