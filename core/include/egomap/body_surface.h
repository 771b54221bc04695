// Body surface approximation (METHOD.md section 2): a fixed-topology trunk/head crude mesh whose
// vertices ride on canonical trunk/head bones, and 8 limb capsules.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "egomap/humanoid.h"
#include "egomap/math.h"
#include "egomap/measurements.h"
#include "egomap/status.h"

namespace egomap {

enum class LimbSegment : int {
  kLeftUpperArm = 0,
  kLeftLowerArm,
  kRightUpperArm,
  kRightLowerArm,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kRightUpperLeg,
  kRightLowerLeg,
  kCount
};
constexpr int kLimbSegmentCount = 8;
enum class Limb : int { kLeftArm = 0, kRightArm, kLeftLeg, kRightLeg, kCount };
constexpr int kLimbCount = 4;

inline constexpr int Index(LimbSegment s) { return static_cast<int>(s); }
inline constexpr int Index(Limb l) { return static_cast<int>(l); }
const char* LimbSegmentName(LimbSegment s);  // "leftUpperArm", ...
Limb LimbOf(LimbSegment s);
LimbSegment UpperSegment(Limb l);
LimbSegment LowerSegment(Limb l);
HumanBone LimbRootBone(Limb l);  // upperArm / upperLeg
HumanBone LimbMidBone(Limb l);   // lowerArm / lowerLeg
HumanBone LimbEndBone(Limb l);   // hand / foot
HumanBone SegmentStartBone(LimbSegment s);
HumanBone SegmentEndBone(LimbSegment s);

// The 8 joints with egocentric coordinates (METHOD.md section 1, Appendix D: four limbs, data
// stored twice per limb), in this order: leftLowerArm (elbow), leftHand, rightLowerArm,
// rightHand, leftLowerLeg (knee), leftFoot, rightLowerLeg, rightFoot. Joint j is on limb j / 2.
constexpr int kEgocentricJointCount = 8;
HumanBone EgocentricJointBone(int joint);
Limb EgocentricJointLimb(int joint);
bool IsEndJoint(int joint);  // hand / foot (odd j); mid joints (elbow / knee) are even
// The joint of the mirrored limb (left <-> right), same kind (mid / end); -1 when out of range.
int MirrorEgocentricJoint(int joint);

// Fixed trunk/head mesh topology: same vertex and triangle ids on every character.
// Closed mesh: 31 vertices, 58 triangles (docs/body-surface.md lists them).
constexpr int kTrunkVertexCount = 31;
constexpr int kTrunkTriangleCount = 58;  // 30..60
// Surface element ids: triangles 0..kTrunkTriangleCount-1, then the 8 capsules.
constexpr int kSurfaceElementCount = kTrunkTriangleCount + kLimbSegmentCount;
inline constexpr int CapsuleElementId(LimbSegment s) { return kTrunkTriangleCount + Index(s); }

struct TrunkTopology {
  std::array<HumanBone, kTrunkVertexCount> vertexAnchor;          // bone each vertex rides on
  std::array<const char*, kTrunkVertexCount> vertexName;          // "navel", "chin", ...
  std::array<std::array<uint8_t, 3>, kTrunkTriangleCount> triangles;  // counter-clockwise seen from outside
  std::array<HumanBone, kTrunkTriangleCount> triangleAnchor;      // bone the triangle's kinematic path starts from
};
const TrunkTopology& GetTrunkTopology();
// The topology is left/right symmetric: the mirror image (through the body's sagittal plane) of
// vertex v is MirroredTrunkVertex(v), of triangle (a, b, c) the triangle
// MirroredTrunkTriangle(t) = (m(a), m(c), m(b)) (the order flips so it stays counter-clockwise).
int MirroredTrunkVertex(int v);
int MirroredTrunkTriangle(int t);
LimbSegment MirroredSegment(LimbSegment s);  // leftUpperArm <-> rightUpperArm, ...
// Index of a vertex by name ("navel", "mouth", ...), -1 if unknown.
int FindTrunkVertex(const std::string& name);

// A humanoid pose in world space: canonical bone positions and canonical-frame rotations
// (see character.h for the canonical frame). Bones missing from the map are filled in by the
// Character (optional bones take their parent's values).
struct HumanoidPose {
  std::array<glm::vec3, kHumanBoneCount> positionWorld;
  std::array<glm::quat, kHumanBoneCount> rotationWorld;
};

// The end effectors as elements of their own (docs/body-surface.md "Hands and feet"): the hand
// with its fingers, the foot with its heel, sole and toes, in Limb order (leftHand, rightHand,
// leftFoot, rightFoot). Each is a set of skin points in its end bone's canonical frame, relative
// to the joint: the support points of the effector's skin (and of the limb's end ring) in
// kEffectorDirectionCount fixed directions, so max_k dot(point_k, u) is the effector's extent
// from the joint toward u (the touching point's distance) for any direction u.
constexpr int kEffectorCount = kLimbCount;
constexpr int kEffectorDirectionCount = 26;  // the cube's 6 faces, 12 edges and 8 corners
// Named contact points per effector: hand: palm centre, back of the hand, fingertip; foot: heel,
// sole (under the ball of the foot), toe tip.
constexpr int kContactPointCount = 3;
struct EffectorShape {
  std::array<glm::vec3, kEffectorDirectionCount> pointCanonical{};
  std::array<glm::vec3, kContactPointCount> contactPointCanonical{};
  // False (a calibration file without effectors): no extent known, the capsule radius at the
  // joint stands for it (EgocentricJointRadius), as before effectors existed.
  bool calibrated = false;
};
const char* EffectorName(Limb limb);                    // "leftHand", ..., "rightFoot"
const char* ContactPointName(Limb limb, int point);     // "palm", "backOfHand", "fingertip", ...
glm::vec3 EffectorDirection(int k);                     // unit direction k of the support points
// max_k dot(pointCanonical[k], directionCanonical): the effector's extent from its joint toward a
// unit direction in the end bone's canonical frame (never negative: the joint is inside).
float EffectorExtent(const EffectorShape& shape, const glm::vec3& directionCanonical);
// The support points of a point set: for each direction k, the point with the largest
// dot(point, EffectorDirection(k)). `count` > 0.
std::array<glm::vec3, kEffectorDirectionCount> SupportPoints(const glm::vec3* points, int count);

// Per-character calibration. Vertex offsets are expressed in the anchor bone's canonical frame
// (character.h), so they turn with the bone and mean the same on every character.
struct BodySurfaceCalibration {
  std::array<glm::vec3, kTrunkVertexCount> vertexOffsetCanonical{};
  std::array<float, kLimbSegmentCount> capsuleRadius{};
  std::array<EffectorShape, kEffectorCount> effector{};  // hands and feet (Limb order)
  std::string source = "none";  // "skin", "measurements", "bones", "file"
  // What calibration had to guess (e.g. a ray that missed the skin and took the measurement
  // estimate). Informational.
  std::vector<std::string> warnings;
  // What the hands' and feet's calibration had to guess (an effector with too few skin vertices,
  // or none, took the estimate). Informational, kept apart from `warnings`, which is about the
  // capsules and the trunk/head mesh.
  std::vector<std::string> effectorWarnings;
};

struct SurfaceTriangle {
  glm::vec3 aWorld, bWorld, cWorld;
  glm::vec3 normalWorld;    // outward unit normal (zero for a degenerate triangle)
  // Element frame R_e: +Y along the median from a to mid(b, c), +Z the normal (identity when
  // degenerate). Mirror-covariant, unlike an edge-based frame (docs/egocentric-coordinates.md).
  glm::quat frameWorld;
  float area = 0.0f;
};

struct SurfaceCapsule {
  glm::vec3 startWorld, endWorld;  // axis from the segment's joint to its child
  float radius = 0.0f;
  glm::quat frameWorld;  // the start bone's canonical frame (y along the axis)
  float length = 0.0f;
};

struct PosedSurface {
  std::array<glm::vec3, kTrunkVertexCount> verticesWorld;
  std::array<SurfaceTriangle, kTrunkTriangleCount> triangles;
  std::array<SurfaceCapsule, kLimbSegmentCount> capsules;
};

// Poses the surface. No allocation.
void PoseBodySurface(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                     PosedSurface* out);
// The capsule part of PoseBodySurface alone, for a pose whose trunk/head anchor bones have not
// moved since `out` was posed (the Retargeter's second pass re-poses only the solved limbs).
void PoseSurfaceCapsules(const BodySurfaceCalibration& calibration, const HumanoidPose& pose,
                         PosedSurface* out);

}  // namespace egomap
