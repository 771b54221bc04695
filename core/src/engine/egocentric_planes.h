// Egocentric planes: the spatial order of limb segments (METHOD.md section 5, Appendix B).
//
// For each limb segment i (8) and each segment j of the three other limbs (6) a separating plane
// ep_{i|j} between the capsules i and j is built on the source and stored relative to segment j
// ("the egocentric plane of segment j built on segment i"): 4 x 2 x 6 = 48 planes (Appendix D).
// On the target each plane is denormalised on segment j', relaxed against ep+ (Appendix B) and
// used as a half-space constraint for segment i' by the limb IK (limb_ik.h).
// Choices are documented in docs/planes-and-ik.md.
#pragma once
#include <array>

#include "egomap/body_surface.h"
#include "egomap/math.h"
#include "egomap/status.h"

namespace egomap {

constexpr int kEgocentricPlaneCount = 48;
constexpr int kPlanesPerSegment = 6;

// Index of ep_{constrained|reference} in the 48 planes (constrained * 6 + k, k running over the
// six segments of the other limbs in increasing order); -1 when both are on the same limb.
int EgocentricPlaneIndex(LimbSegment constrained, LimbSegment reference);
LimbSegment EgocentricPlaneConstrained(int index);
LimbSegment EgocentricPlaneReference(int index);

// A plane in world space: the half-space in front of it is n . (x - point) >= 0.
struct WorldPlane {
  glm::vec3 pointWorld{0.0f};
  glm::vec3 normalWorld{0.0f, 1.0f, 0.0f};
};

// ep_{i|j}: the separating plane between source capsules i and j, stored relative to segment j.
// The plane's point is  axisPoint_j(axialFraction) + normal * (radius_j + halfGapPerLength *
// length_j), its normal  segmentFrame_j * normalReference  (segmentFrame: see SegmentFrameWorld).
// The tangent part follows each character's own thickness (a contact stays a contact), the gap
// scales with the limb length (the body size); docs/planes-and-ik.md.
struct EgocentricPlane {
  int constrained = 0;                          // segment i, the one the half-space constrains
  int reference = 0;                            // segment j, the one the plane is expressed on
  float axialFraction = 0.0f;                   // t in [0, 1] of the closest point on j's axis
  glm::vec3 normalReference{1.0f, 0.0f, 0.0f};  // unit normal toward i, in j's segment frame
  float halfGapPerLength = 0.0f;  // (gap between the capsule surfaces / 2) / length_j; < 0 inside
  bool degenerate = false;        // the two axes met: the normal came from the fallback rule
  WorldPlane sourceWorld;         // the plane on the source (debug)
};

struct EgocentricPlanes {
  std::array<EgocentricPlane, kEgocentricPlaneCount> planes;
};

// The frame a capsule's plane data is expressed in: +Y exactly along the capsule axis, +Z from the
// capsule's frameWorld (the start bone's canonical frame) made orthogonal to it.
glm::quat SegmentFrameWorld(const SurfaceCapsule& capsule);
// SegmentFrameWorld of the 8 capsules of a posed surface, bit for bit, computed together
// (FramesFromAxes).
std::array<glm::quat, kLimbSegmentCount> SegmentFramesWorld(const PosedSurface& surface);

// Denormalises ep_{i|j} on the capsule j' of another character (METHOD.md section 5).
WorldPlane DenormaliseEgocentricPlane(const EgocentricPlane& plane,
                                      const SurfaceCapsule& reference);

// Signed distance of a capsule's surface to a plane: min over the axis of n . (x - p), minus the
// radius (negative when the capsule pokes through the plane).
float CapsuleSignedDistance(const SurfaceCapsule& capsule, const WorldPlane& plane);

// Builds the 48 planes on a (source) posed surface.
struct ComputeEgocentricPlanes {
  const PosedSurface* surface = nullptr;
  EgocentricPlanes* output = nullptr;
  // Optional: SegmentFramesWorld(*surface), when the caller has it already (several stages read
  // the same posed surface); null: computed here.
  const std::array<glm::quat, kLimbSegmentCount>* segmentFrames = nullptr;
  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

// Appendix B, Fig. 3: k = 1 / (1 + 2^-d).
float RelaxationWeight(float d);
// Appendix B, eq. (3): sigma = k' / (k' + k+); 0.5 when both weights underflow to 0.
float RelaxationSigma(float kPrime, float kPlus);

// A relaxed half-space constraint for segment `constrained` (Appendix B, Fig. 2e). The segment's
// capsule must stay in front of it: n . (x - point) >= radius for every x on its axis.
struct RelaxedPlane {
  glm::vec3 pointWorld{0.0f};
  glm::vec3 normalWorld{0.0f, 1.0f, 0.0f};
  float sigma = 1.0f;   // 1 keeps ep', 0 takes ep+
  float dPrime = 0.0f;  // signed distance of ls'_i to ep'_{i|j}, in units of ls'_i's radius
  float dPlus = 0.0f;   // signed distance of ls'_i to ep+_{i|j}, in units of ls'_i's radius
  int constrained = 0;  // i
  int reference = 0;    // j
};

struct RelaxedPlanes {
  std::array<RelaxedPlane, kEgocentricPlaneCount> relaxed;
  std::array<WorldPlane, kEgocentricPlaneCount> denormalised;  // ep'_{i|j} (debug)
  std::array<WorldPlane, kEgocentricPlaneCount> safe;          // ep+_{i|j} (debug)
};

// Denormalises and relaxes the 48 planes on the TARGET posed surface (Appendix B). No allocation.
struct RelaxEgocentricPlanes {
  const PosedSurface* surface = nullptr;  // the target posed surface
  const EgocentricPlanes* planes = nullptr;
  RelaxedPlanes* output = nullptr;
  // Optional: SegmentFramesWorld(*surface), when the caller has it already (several stages read
  // the same posed surface); null: computed here.
  const std::array<glm::quat, kLimbSegmentCount>* segmentFrames = nullptr;
  Status Validate() const;  // lists every failure
  // Assumes Validate() passes (asserted in debug builds): the caller validates at its boundary
  // (the Retargeter once per frame). Returns Ok.
  Status Run() const;
};

// The six relaxed planes constraining `segment` (ep_{segment|j} for the six j of the other limbs).
void PlanesConstrainingSegment(const RelaxedPlanes& planes, LimbSegment segment,
                               const RelaxedPlane** out6);

}  // namespace egomap
