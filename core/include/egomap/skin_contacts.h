// Contact measured on the skin (METHOD.md section 8; docs/evaluation.md "Contact on the skin"):
// a character's skin, posed by linear blend skinning and split into canonical body parts by the
// dominant joint of each vertex, or its crude body surface (capsules, hand spheres, trunk/head
// mesh) tessellated into the same part-labelled triangle mesh when it has no skin. A source
// contact is a pair of parts within 1 cm; on the target the same pair's skin gap and penetration
// depth decide whether it was kept. No allocation per frame once created.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "egomap/asset.h"
#include "egomap/character.h"
#include "egomap/span.h"
#include "egomap/status.h"

namespace egomap {

enum class BodyPart : int {
  kHead = 0,
  kNeck,
  kChest,
  kAbdomen,
  kPelvis,
  kLeftUpperArm,
  kLeftLowerArm,
  kLeftHand,
  kRightUpperArm,
  kRightLowerArm,
  kRightHand,
  kLeftUpperLeg,
  kLeftLowerLeg,
  kLeftFoot,
  kRightUpperLeg,
  kRightLowerLeg,
  kRightFoot,
  kCount
};
constexpr int kBodyPartCount = static_cast<int>(BodyPart::kCount);
inline constexpr int Index(BodyPart p) { return static_cast<int>(p); }
const char* BodyPartName(BodyPart part);  // "head", "leftHand", ...
// hips -> pelvis, spine -> abdomen, chest / upperChest / shoulders -> chest, toes -> foot.
BodyPart BodyPartOfBone(HumanBone bone);

// The part pairs a contact is looked for on: a hand, forearm or foot against any part that is not
// of the same limb (two effectors once). Fixed order, the same on every character.
struct PartPair {
  uint8_t effector = 0;  // BodyPart
  uint8_t body = 0;
};
constexpr int kMaxPartPairs = 80;
struct PartPairList {
  std::array<PartPair, kMaxPartPairs> pairs{};
  int count = 0;
};
const PartPairList& ContactPartPairs();
// Index of a pair in ContactPartPairs(), -1 when it is not one.
int ContactPartPairIndex(const PartPair& pair);

// A triangle mesh whose vertices and triangles carry a BodyPart (fixed topology).
struct PartMesh {
  std::vector<uint32_t> triangles;   // 3 vertex indices per triangle
  std::vector<uint8_t> vertexPart;   // BodyPart of each vertex
  std::array<std::vector<uint32_t>, kBodyPartCount> partVertices;
  std::array<std::vector<uint32_t>, kBodyPartCount> partTriangles;  // triangle ids
  int vertexCount() const { return static_cast<int>(vertexPart.size()); }
  int triangleCount() const { return static_cast<int>(triangles.size() / 3); }
};

// One posed frame of a PartMesh, with what the distance queries use.
struct PosedPartMesh {
  std::vector<glm::vec3> positionWorld;
  std::vector<glm::vec3> normalWorld;         // area-weighted face normals, unit (0 if none)
  std::vector<glm::vec4> triangleSphereWorld;  // centre and radius, for culling
  std::array<glm::vec3, kBodyPartCount> partMinWorld{};
  std::array<glm::vec3, kBodyPartCount> partMaxWorld{};
};

// Skin gap and penetration depth between two parts (metres). The gap is the smallest distance
// from a vertex of either part to a triangle of the other (0 when they interpenetrate); the depth
// is the deepest vertex of either part inside the other. Inside = within the other part's bounding
// box and behind its surface at the nearest point, by the vertex normals interpolated there: it
// needs no closed mesh (parts are open where they were cut from the body, and real skins have
// holes), unlike ray parity. `cutoff`: parts whose boxes are farther apart than this are not
// searched (gap = the box distance, depth 0).
struct PartPairDistance {
  float gap = 0.0f;
  float depth = 0.0f;
};
PartPairDistance MeasurePartPair(const PartMesh& mesh, const PosedPartMesh& posed, int partA,
                                 int partB, float cutoff = 1e30f);
// Fills normals, triangle spheres and part boxes from positionWorld. No allocation once sized.
void FinishPosedPartMesh(const PartMesh& mesh, PosedPartMesh* posed);
// Sizes `posed` for `mesh` (the one allocation).
void ResizePosedPartMesh(const PartMesh& mesh, PosedPartMesh* posed);
// Builds the per-part lists from `triangles` and `vertexPart` (a triangle goes to the part of the
// majority of its vertices, else its first vertex's).
void IndexPartMesh(PartMesh* mesh);

// The linear blend skinning data of a character: every skinned primitive of the asset, one vertex
// list. Vertex parts: the dominant joint (largest weight), walked up the skeleton to the nearest
// joint of the humanoid map, BodyPartOfBone.
struct SkinModel {
  PartMesh mesh;
  std::vector<glm::vec3> bindPosition;
  std::vector<glm::u16vec4> influence;  // indices into skinningJoint
  std::vector<glm::vec4> weight;
  std::vector<int> skinningJoint;       // skeleton joint of each skinning matrix
  std::vector<glm::mat4> inverseBind;
};
// Fails when the asset has no skinned triangles. Without a character (null) every vertex is in
// the pelvis part: skinning alone.
Expected<SkinModel> BuildSkinModel(const Asset& asset, const Character* character);
// positionsOut[i] = sum_k w_k (G_j IBM_j) p_i; `skinning` is scratch (sized once). No allocation
// when the outputs have the right size.
void SkinPositions(const SkinModel& model, Span<const glm::mat4> jointGlobal,
                   std::vector<glm::mat4>* skinning, std::vector<glm::vec3>* positionsOut);

// The crude surface as a PartMesh: each capsule tessellated (arms, legs); each hand a capsule of
// the wrist's radius from the wrist along the hand bone, 0.108 of the height long to the fingertip
// (the crude surface has no hand: its hand is the forearm capsule's end sphere, which cannot
// touch a mouth the palm covers); each foot a sphere of the ankle's radius; the trunk/head
// triangles by their anchor bone's part. `height`: the character's.
const PartMesh& CrudePartMesh();
void PoseCrudePartMesh(const PosedSurface& surface, const HumanoidPose& pose, float height,
                       PosedPartMesh* posed);

struct SkinContactOptions {
  float sourceContactDistance = 0.01f;  // metres: source parts this close are in contact
  float keptGapShare = 0.015f;          // of the target height
  float keptExtraDepth = 0.01f;         // metres beyond the source's own depth
  // Measure each contact's ContactSpot (source contacts, and target contacts not kept): what the
  // sweep's surface / mapping split needs; about a third more per frame with contacts, so off for
  // the per-frame readouts.
  bool contactSpots = false;
};

// Where the crude surface lies against the skin at a contact (docs/evaluation.md "What the sweep
// shows"): at the effector vertex nearest (or deepest) to the touched part, and at the touched
// part's skin point nearest it, the signed distance (metres, positive outside) of each to the crude
// element that stands for the touched part (the trunk/head mesh, or that limb's capsule). Both 0
// when the touched part is a hand or a foot (no crude element) or the surface is crude.
struct ContactSpot {
  float skinOutsideCrude = 0.0f;      // the touched skin point's distance to its crude element
  float effectorOutsideCrude = 0.0f;  // the effector vertex's distance to that element
};

struct SkinContact {
  PartPair pair;
  float sourceGap = 0.0f;    // metres
  float sourceDepth = 0.0f;  // metres
  float targetGap = 0.0f;
  float targetDepth = 0.0f;
  float targetGapShare = 0.0f;  // targetGap / targetHeight
  // targetGap / targetHeight - sourceGap / sourceHeight (0 when source = target).
  float gapChange = 0.0f;
  ContactSpot sourceSpot;  // found with the source contact
  ContactSpot targetSpot;  // measured on the target when the contact is not kept
  bool measured = false;  // false when the target has no skin on one of the two parts
  bool kept = false;
};

struct SkinContactFrame {
  std::array<SkinContact, kMaxPartPairs> contacts{};
  float sourceHeight = 0.0f;
  float targetHeight = 0.0f;  // set by MeasureTargetContacts
  int count = 0;     // source contacts this frame
  int measured = 0;  // of them, measured on the target
  int kept = 0;
  float maxGapShare = 0.0f;   // max targetGap / targetHeight over measured contacts
  float maxExtraDepth = 0.0f;  // max (targetDepth - sourceDepth), metres, floored at 0
};

// One character's measured surface: its skin when the asset has one, else its crude surface.
class ContactSurface {
 public:
  // `asset` may be null (crude surface).
  static Expected<ContactSurface> Create(const Character& character, const Asset* asset);
  // Poses the surface from the character's local transforms. No allocation.
  Status Pose(Span<const Transform> local);
  bool isSkin() const { return isSkin_; }
  // The character's crude surface in the same pose (posed with the skin, for ContactSpot).
  const PosedSurface& crude() const { return surface_; }
  const PartMesh& mesh() const { return isSkin_ ? skin_.mesh : CrudePartMesh(); }
  const PosedPartMesh& posed() const { return posed_; }
  bool HasPart(int part) const { return !mesh().partTriangles[part].empty(); }
  const Character& character() const { return *character_; }

 private:
  const Character* character_ = nullptr;
  bool isSkin_ = false;
  SkinModel skin_;
  std::vector<glm::mat4> global_, skinning_;
  HumanoidPose pose_{};
  PosedSurface surface_{};
  PosedPartMesh posed_;
};

// The spot of a part pair on a posed surface (both 0 on a crude surface).
ContactSpot MeasureContactSpot(const ContactSurface& surface, const PartPair& pair);

// The source contacts of a posed source surface (pairs within sourceContactDistance).
void FindSourceContacts(const ContactSurface& source, const SkinContactOptions& options,
                        SkinContactFrame* out);
// Measures the contacts of `frame` (from FindSourceContacts) on a posed target surface.
void MeasureTargetContacts(const ContactSurface& target, const SkinContactOptions& options,
                           SkinContactFrame* frame);

// Both sides of a retargeting: measures a frame from the two characters' local transforms.
class SkinContactEvaluator {
 public:
  // The assets may be null or unskinned: that side is measured on its crude surface.
  static Expected<SkinContactEvaluator> Create(const Character& source, const Asset* sourceAsset,
                                               const Character& target, const Asset* targetAsset,
                                               const SkinContactOptions& options = {});
  // No allocation.
  Status Measure(Span<const Transform> sourceLocal, Span<const Transform> targetLocal,
                 SkinContactFrame* out);
  const ContactSurface& source() const { return source_; }
  const ContactSurface& target() const { return target_; }

 private:
  ContactSurface source_, target_;
  SkinContactOptions options_;
};

// One part pair's contacts over a clip (index: ContactPartPairs() order).
struct SkinPairSummary {
  int measured = 0;
  int kept = 0;
  int floating = 0;  // missed by the gap: farther than keptGapShare of the target height
  int sinking = 0;   // missed by the depth: deeper than keptExtraDepth beyond the source's
  float maxGapShare = 0.0f;
  float maxExtraDepth = 0.0f;  // metres, floored at 0
  // Why the misses happen (ContactSpot, shares of the height, means over the missed contacts of
  // each kind): `surface` = target minus source skinOutsideCrude (the target's crude element lies
  // that much deeper inside its skin than the source's does), `mapping` = source minus target
  // effectorOutsideCrude (the mapping put the effector that much nearer its crude element than
  // the source's was). Sinking depth beyond the source's is about surface + mapping. A miss that
  // both sinks and floats counts as sinking.
  float sinkingSurfaceShare = 0.0f, sinkingMappingShare = 0.0f;
  float floatingSurfaceShare = 0.0f, floatingMappingShare = 0.0f;
};

// A clip's skin contacts summed over frames. Lengths: gaps as shares of the target height,
// depths in metres.
struct SkinContactSummary {
  int frames = 0;
  int contactFrames = 0;  // frames with a source contact
  int contacts = 0;       // source contacts (pair-frames)
  int measured = 0;       // of them, measured on the target (both parts have skin)
  int kept = 0;
  float keptFraction = -1.0f;  // kept / measured; -1 when nothing was measured
  float meanGapShare = 0.0f;
  float maxGapShare = 0.0f;
  float meanExtraDepth = 0.0f;  // mean of max(0, targetDepth - sourceDepth)
  float maxExtraDepth = 0.0f;
  float meanAbsGapChange = 0.0f;
  std::array<SkinPairSummary, kMaxPartPairs> pairs{};  // where the misses are, and why
  bool contactSpots = false;  // the pairs' surface / mapping shares were measured
};

class SkinContactAccumulator {
 public:
  explicit SkinContactAccumulator(const SkinContactOptions& options = {}) : options_(options) {}
  void Add(const SkinContactFrame& frame);
  SkinContactSummary Summary() const;

 private:
  SkinContactOptions options_;
  SkinContactSummary sums_;
  double gapSum_ = 0.0, depthSum_ = 0.0, changeSum_ = 0.0;
  // Per pair: the ContactSpot shares (surface, mapping) and count of the sinking misses, then of
  // the floating ones.
  std::array<std::array<double, 6>, kMaxPartPairs> spotSums_{};
};

}  // namespace egomap
