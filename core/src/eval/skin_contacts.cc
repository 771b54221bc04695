// Contact measured on the skin (METHOD.md section 8; docs/evaluation.md "Contact on the skin").
#include "egomap/skin_contacts.h"

#include <algorithm>
#include <cmath>

#include "engine/geometry.h"

namespace egomap {
namespace {

constexpr BodyPart kLimbParts[4][3] = {
    {BodyPart::kLeftUpperArm, BodyPart::kLeftLowerArm, BodyPart::kLeftHand},
    {BodyPart::kRightUpperArm, BodyPart::kRightLowerArm, BodyPart::kRightHand},
    {BodyPart::kLeftUpperLeg, BodyPart::kLeftLowerLeg, BodyPart::kLeftFoot},
    {BodyPart::kRightUpperLeg, BodyPart::kRightLowerLeg, BodyPart::kRightFoot}};

int LimbOfPart(int part) {
  for (int limb = 0; limb < 4; ++limb)
    for (BodyPart p : kLimbParts[limb])
      if (Index(p) == part) return limb;
  return -1;
}

// What touches: the hands, the forearms and the feet (METHOD.md section 3: the end effectors and
// the forearm of folded arms).
bool IsEffector(int part) {
  switch (static_cast<BodyPart>(part)) {
    case BodyPart::kLeftHand:
    case BodyPart::kRightHand:
    case BodyPart::kLeftLowerArm:
    case BodyPart::kRightLowerArm:
    case BodyPart::kLeftFoot:
    case BodyPart::kRightFoot: return true;
    default: return false;
  }
}

PartPairList MakePairs() {
  PartPairList list;
  for (int e = 0; e < kBodyPartCount; ++e) {
    if (!IsEffector(e)) continue;
    for (int b = 0; b < kBodyPartCount; ++b) {
      if (b == e || LimbOfPart(b) == LimbOfPart(e)) continue;
      if (IsEffector(b) && b < e) continue;  // two effectors: once
      list.pairs[list.count++] = PartPair{static_cast<uint8_t>(e), static_cast<uint8_t>(b)};
    }
  }
  return list;
}

float BoxDistance(const glm::vec3& p, const glm::vec3& lo, const glm::vec3& hi) {
  const glm::vec3 d = glm::max(glm::max(lo - p, p - hi), glm::vec3(0.0f));
  return glm::length(d);
}

float BoxBoxDistance(const glm::vec3& loA, const glm::vec3& hiA, const glm::vec3& loB,
                     const glm::vec3& hiB) {
  const glm::vec3 d = glm::max(glm::max(loA - hiB, loB - hiA), glm::vec3(0.0f));
  return glm::length(d);
}

// Nearest point of part `part` to `p`: unsigned distance and whether p is behind the surface
// there (interpolated vertex normal). `best` starts as the largest distance of interest.
struct Nearest {
  float distance = 1e30f;
  bool behind = false;
};

Nearest NearestOnPart(const PartMesh& mesh, const PosedPartMesh& posed, int part,
                      const glm::vec3& p, float limit) {
  Nearest out;
  out.distance = limit;
  const std::vector<glm::vec3>& x = posed.positionWorld;
  for (uint32_t t : mesh.partTriangles[part]) {
    const glm::vec4& s = posed.triangleSphereWorld[t];
    if (glm::length(p - glm::vec3(s)) - s.w >= out.distance) continue;
    const uint32_t ia = mesh.triangles[3 * t], ib = mesh.triangles[3 * t + 1],
                   ic = mesh.triangles[3 * t + 2];
    const TrianglePoint q = ClosestPointOnTriangle(p, x[ia], x[ib], x[ic]);
    const float d = glm::length(p - q.point);
    if (d >= out.distance) continue;
    out.distance = d;
    const glm::vec3 n = q.barycentric.x * posed.normalWorld[ia] +
                        q.barycentric.y * posed.normalWorld[ib] +
                        q.barycentric.z * posed.normalWorld[ic];
    out.behind = glm::dot(p - q.point, n) < 0.0f;
  }
  return out;
}

// One direction of MeasurePartPair: the vertices of `from` against the triangles of `to`.
void MeasureOneWay(const PartMesh& mesh, const PosedPartMesh& posed, int from, int to,
                   PartPairDistance* out) {
  const glm::vec3& lo = posed.partMinWorld[to];
  const glm::vec3& hi = posed.partMaxWorld[to];
  for (uint32_t v : mesh.partVertices[from]) {
    const glm::vec3& p = posed.positionWorld[v];
    const float box = BoxDistance(p, lo, hi);
    // Outside the box: it cannot be inside, and only matters if it may beat the gap.
    if (box > 0.0f && box >= out->gap) continue;
    const Nearest n = NearestOnPart(mesh, posed, to, p, box > 0.0f ? out->gap : 1e30f);
    if (n.distance >= 1e30f) continue;
    if (box == 0.0f && n.behind) {
      out->depth = std::max(out->depth, n.distance);
    } else {
      out->gap = std::min(out->gap, n.distance);
    }
  }
}

// Local frame (u, v) perpendicular to a unit axis.
void Perpendiculars(const glm::vec3& axis, glm::vec3* u, glm::vec3* v) {
  const glm::vec3 helper = std::fabs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  *u = glm::normalize(glm::cross(axis, helper));
  *v = glm::cross(axis, *u);
}

// Crude tessellation: kAround vertices per ring, kCapRings rings per hemisphere (the last one at
// the equator), a pole at each end.
constexpr int kAround = 12;
constexpr int kCapRings = 3;
constexpr int kRings = 2 * kCapRings;
constexpr int kCapsuleVertices = 2 + kRings * kAround;
constexpr int kCrudeSolidCount = kLimbSegmentCount + 4;  // 8 capsules, 2 hand and 2 foot spheres

BodyPart SegmentPart(LimbSegment s) {
  switch (s) {
    case LimbSegment::kLeftUpperArm: return BodyPart::kLeftUpperArm;
    case LimbSegment::kLeftLowerArm: return BodyPart::kLeftLowerArm;
    case LimbSegment::kRightUpperArm: return BodyPart::kRightUpperArm;
    case LimbSegment::kRightLowerArm: return BodyPart::kRightLowerArm;
    case LimbSegment::kLeftUpperLeg: return BodyPart::kLeftUpperLeg;
    case LimbSegment::kLeftLowerLeg: return BodyPart::kLeftLowerLeg;
    case LimbSegment::kRightUpperLeg: return BodyPart::kRightUpperLeg;
    default: return BodyPart::kRightLowerLeg;
  }
}

// The crude element standing for a touched part: its capsule (limb segments), the trunk/head mesh
// (trunk and head parts), none (hands, feet: -1).
int CrudeSegmentOfPart(int part) {
  for (int s = 0; s < kLimbSegmentCount; ++s)
    if (Index(SegmentPart(static_cast<LimbSegment>(s))) == part) return s;
  return -1;
}
bool IsTrunkPart(int part) { return part <= Index(BodyPart::kPelvis); }

// Signed distance (positive outside) of p to the crude element standing for `part`.
float CrudeDistance(const PosedSurface& crude, int part, const glm::vec3& p) {
  const int segment = CrudeSegmentOfPart(part);
  if (segment >= 0) return ProjectOnCapsule(p, crude.capsules[segment]).signedDistance;
  return SignedDistanceToTrunk(p, crude).signedDistance;
}

// Solid k: capsules 0..7, then the sphere closing each lower segment (hand, hand, foot, foot).
constexpr LimbSegment kSphereSegment[4] = {LimbSegment::kLeftLowerArm, LimbSegment::kRightLowerArm,
                                           LimbSegment::kLeftLowerLeg,
                                           LimbSegment::kRightLowerLeg};
// Wrist to fingertip as a share of the height (docs/measurements.md, the `handLength` default).
constexpr float kHandLengthShare = 0.108f;
constexpr BodyPart kSpherePart[4] = {BodyPart::kLeftHand, BodyPart::kRightHand,
                                     BodyPart::kLeftFoot, BodyPart::kRightFoot};

PartMesh MakeCrudePartMesh() {
  PartMesh mesh;
  const TrunkTopology& topology = GetTrunkTopology();
  for (int v = 0; v < kTrunkVertexCount; ++v)
    mesh.vertexPart.push_back(static_cast<uint8_t>(BodyPartOfBone(topology.vertexAnchor[v])));
  for (int t = 0; t < kTrunkTriangleCount; ++t)
    for (int k = 0; k < 3; ++k) mesh.triangles.push_back(topology.triangles[t][k]);
  for (int solid = 0; solid < kCrudeSolidCount; ++solid) {
    const BodyPart part = solid < kLimbSegmentCount ? SegmentPart(static_cast<LimbSegment>(solid))
                                                    : kSpherePart[solid - kLimbSegmentCount];
    const uint32_t base = static_cast<uint32_t>(mesh.vertexPart.size());
    for (int i = 0; i < kCapsuleVertices; ++i) mesh.vertexPart.push_back(static_cast<uint8_t>(part));
    // Vertex layout: pole A (0), ring r vertex i (1 + r kAround + i), pole B (last).
    auto ring = [&](int r, int i) { return base + 1 + r * kAround + (i % kAround); };
    const uint32_t poleB = base + kCapsuleVertices - 1;
    for (int i = 0; i < kAround; ++i) {
      // Outward winding: the axis runs from A to B; ring vertices turn from u to v.
      mesh.triangles.insert(mesh.triangles.end(), {base, ring(0, i + 1), ring(0, i)});
      for (int r = 0; r + 1 < kRings; ++r)
        mesh.triangles.insert(mesh.triangles.end(), {ring(r, i), ring(r, i + 1), ring(r + 1, i + 1),
                                                     ring(r, i), ring(r + 1, i + 1), ring(r + 1, i)});
      mesh.triangles.insert(mesh.triangles.end(), {poleB, ring(kRings - 1, i),
                                                   ring(kRings - 1, i + 1)});
    }
  }
  IndexPartMesh(&mesh);
  return mesh;
}

// Writes one capsule's kCapsuleVertices positions from `first`.
void PoseCapsule(const glm::vec3& a, const glm::vec3& b, float radius, glm::vec3* first) {
  const glm::vec3 d = b - a;
  const float length = glm::length(d);
  const glm::vec3 axis = length > 1e-9f ? d / length : glm::vec3(0, 1, 0);
  glm::vec3 u, v;
  Perpendiculars(axis, &u, &v);
  int k = 0;
  first[k++] = a - axis * radius;
  for (int r = 0; r < kRings; ++r) {
    // Polar angle from the A pole: cap rings reach the equator, then the B cap mirrors them.
    const bool capA = r < kCapRings;
    const int step = capA ? r + 1 : kRings - r;
    const float polar = 1.5707963f * static_cast<float>(step) / kCapRings;
    const float along = -std::cos(polar) * radius;
    const glm::vec3 centre = capA ? a + axis * along : b - axis * along;
    const float ringRadius = std::sin(polar) * radius;
    for (int i = 0; i < kAround; ++i) {
      const float phi = 6.2831853f * static_cast<float>(i) / kAround;
      first[k++] = centre + ringRadius * (std::cos(phi) * u + std::sin(phi) * v);
    }
  }
  first[k] = b + axis * radius;
}

}  // namespace

const char* BodyPartName(BodyPart part) {
  static const char* const kNames[kBodyPartCount] = {
      "head",          "neck",          "chest",        "abdomen",       "pelvis",
      "leftUpperArm",  "leftLowerArm",  "leftHand",     "rightUpperArm", "rightLowerArm",
      "rightHand",     "leftUpperLeg",  "leftLowerLeg", "leftFoot",      "rightUpperLeg",
      "rightLowerLeg", "rightFoot"};
  const int i = Index(part);
  return i >= 0 && i < kBodyPartCount ? kNames[i] : "unknown";
}

BodyPart BodyPartOfBone(HumanBone bone) {
  switch (bone) {
    case HumanBone::kHips: return BodyPart::kPelvis;
    case HumanBone::kSpine: return BodyPart::kAbdomen;
    case HumanBone::kChest:
    case HumanBone::kUpperChest:
    case HumanBone::kLeftShoulder:
    case HumanBone::kRightShoulder: return BodyPart::kChest;
    case HumanBone::kNeck: return BodyPart::kNeck;
    case HumanBone::kHead: return BodyPart::kHead;
    case HumanBone::kLeftUpperArm: return BodyPart::kLeftUpperArm;
    case HumanBone::kLeftLowerArm: return BodyPart::kLeftLowerArm;
    case HumanBone::kLeftHand: return BodyPart::kLeftHand;
    case HumanBone::kRightUpperArm: return BodyPart::kRightUpperArm;
    case HumanBone::kRightLowerArm: return BodyPart::kRightLowerArm;
    case HumanBone::kRightHand: return BodyPart::kRightHand;
    case HumanBone::kLeftUpperLeg: return BodyPart::kLeftUpperLeg;
    case HumanBone::kLeftLowerLeg: return BodyPart::kLeftLowerLeg;
    case HumanBone::kLeftFoot:
    case HumanBone::kLeftToes: return BodyPart::kLeftFoot;
    case HumanBone::kRightUpperLeg: return BodyPart::kRightUpperLeg;
    case HumanBone::kRightLowerLeg: return BodyPart::kRightLowerLeg;
    default: return BodyPart::kRightFoot;
  }
}

const PartPairList& ContactPartPairs() {
  static const PartPairList list = MakePairs();
  return list;
}

int ContactPartPairIndex(const PartPair& pair) {
  // The list is in (effector, body) order, so a lookup table is not worth it (71 entries).
  const PartPairList& list = ContactPartPairs();
  for (int k = 0; k < list.count; ++k)
    if (list.pairs[k].effector == pair.effector && list.pairs[k].body == pair.body) return k;
  return -1;
}

void IndexPartMesh(PartMesh* mesh) {
  for (auto& list : mesh->partVertices) list.clear();
  for (auto& list : mesh->partTriangles) list.clear();
  for (int v = 0; v < mesh->vertexCount(); ++v) mesh->partVertices[mesh->vertexPart[v]].push_back(v);
  for (int t = 0; t < mesh->triangleCount(); ++t) {
    const uint8_t a = mesh->vertexPart[mesh->triangles[3 * t]],
                  b = mesh->vertexPart[mesh->triangles[3 * t + 1]],
                  c = mesh->vertexPart[mesh->triangles[3 * t + 2]];
    const uint8_t part = (b == c && a != b) ? b : a;
    mesh->partTriangles[part].push_back(static_cast<uint32_t>(t));
  }
}

void ResizePosedPartMesh(const PartMesh& mesh, PosedPartMesh* posed) {
  posed->positionWorld.resize(mesh.vertexCount());
  posed->normalWorld.resize(mesh.vertexCount());
  posed->triangleSphereWorld.resize(mesh.triangleCount());
}

void FinishPosedPartMesh(const PartMesh& mesh, PosedPartMesh* posed) {
  const std::vector<glm::vec3>& x = posed->positionWorld;
  std::fill(posed->normalWorld.begin(), posed->normalWorld.end(), glm::vec3(0.0f));
  for (int t = 0; t < mesh.triangleCount(); ++t) {
    const uint32_t ia = mesh.triangles[3 * t], ib = mesh.triangles[3 * t + 1],
                   ic = mesh.triangles[3 * t + 2];
    const glm::vec3 n = glm::cross(x[ib] - x[ia], x[ic] - x[ia]);  // twice the area, outward
    posed->normalWorld[ia] += n;
    posed->normalWorld[ib] += n;
    posed->normalWorld[ic] += n;
    const glm::vec3 centre = (x[ia] + x[ib] + x[ic]) / 3.0f;
    const float r = std::max(glm::length(x[ia] - centre),
                             std::max(glm::length(x[ib] - centre), glm::length(x[ic] - centre)));
    posed->triangleSphereWorld[t] = glm::vec4(centre, r);
  }
  for (glm::vec3& n : posed->normalWorld) {
    const float l = glm::length(n);
    n = l > 0.0f ? n / l : glm::vec3(0.0f);
  }
  for (int part = 0; part < kBodyPartCount; ++part) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (uint32_t v : mesh.partVertices[part]) {
      lo = glm::min(lo, x[v]);
      hi = glm::max(hi, x[v]);
    }
    posed->partMinWorld[part] = lo;
    posed->partMaxWorld[part] = hi;
  }
}

PartPairDistance MeasurePartPair(const PartMesh& mesh, const PosedPartMesh& posed, int partA,
                                 int partB, float cutoff) {
  PartPairDistance out;
  if (mesh.partTriangles[partA].empty() || mesh.partTriangles[partB].empty()) {
    out.gap = 1e30f;
    return out;
  }
  const float box = BoxBoxDistance(posed.partMinWorld[partA], posed.partMaxWorld[partA],
                                   posed.partMinWorld[partB], posed.partMaxWorld[partB]);
  if (box > cutoff) {
    out.gap = box;
    return out;
  }
  // Searching only below the cutoff: a gap above it is reported as just above it.
  out.gap = cutoff < 1e29f ? std::nextafter(cutoff, 1e30f) : 1e30f;
  MeasureOneWay(mesh, posed, partA, partB, &out);
  MeasureOneWay(mesh, posed, partB, partA, &out);
  if (out.depth > 0.0f) out.gap = 0.0f;
  return out;
}

Expected<SkinModel> BuildSkinModel(const Asset& asset, const Character* character) {
  SkinModel model;
  std::vector<int> skinBase(asset.skins.size(), 0);
  for (size_t s = 0; s < asset.skins.size(); ++s) {
    const Skin& skin = asset.skins[s];
    skinBase[s] = static_cast<int>(model.skinningJoint.size());
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      model.skinningJoint.push_back(skin.joints[j]);
      model.inverseBind.push_back(j < skin.inverseBindMatrices.size() ? skin.inverseBindMatrices[j]
                                                                      : glm::mat4(1.0f));
    }
  }
  // Part of each skeleton joint: its own canonical bone, else the nearest mapped ancestor's.
  const Skeleton& skeleton = asset.skeleton;
  std::vector<int> jointPart(skeleton.jointCount(), Index(BodyPart::kPelvis));
  std::vector<int> boneOfJoint(skeleton.jointCount(), -1);
  for (int b = 0; b < kHumanBoneCount && character != nullptr; ++b) {
    const int joint = character->humanoid.joint[b];
    if (joint >= 0 && joint < skeleton.jointCount()) boneOfJoint[joint] = b;
  }
  for (int j = 0; j < skeleton.jointCount(); ++j) {
    for (int k = j; k >= 0; k = skeleton.parents[k]) {
      if (boneOfJoint[k] >= 0) {
        jointPart[j] = Index(BodyPartOfBone(static_cast<HumanBone>(boneOfJoint[k])));
        break;
      }
    }
  }
  for (const MeshPrimitive& prim : asset.meshes) {
    if (prim.skin < 0 || prim.skin >= static_cast<int>(asset.skins.size())) continue;
    if (prim.jointIndices.size() != prim.positions.size() ||
        prim.weights.size() != prim.positions.size())
      continue;
    const Skin& skin = asset.skins[prim.skin];
    const uint32_t base = static_cast<uint32_t>(model.bindPosition.size());
    bool valid = true;
    for (size_t i = 0; i < prim.positions.size() && valid; ++i) {
      glm::u16vec4 joints = prim.jointIndices[i];
      const glm::vec4 w = prim.weights[i];
      int dominant = 0;
      // An unused influence (weight 0) may name no joint (a rig's -1, some exporters' garbage):
      // it is skipped, as the calibration skips it; only a weighted one must be in the skin.
      for (int k = 0; k < 4; ++k) {
        if (joints[k] >= skin.joints.size()) {
          if (w[k] != 0.0f || skin.joints.empty()) valid = false;
          joints[k] = 0;
        }
        if (w[k] > w[dominant]) dominant = k;
      }
      if (!valid) break;
      model.bindPosition.push_back(prim.positions[i]);
      model.influence.push_back(glm::u16vec4(joints) +
                                glm::u16vec4(static_cast<uint16_t>(skinBase[prim.skin])));
      model.weight.push_back(w);
      const int joint = skin.joints[joints[dominant]];
      model.mesh.vertexPart.push_back(
          static_cast<uint8_t>(joint >= 0 && joint < skeleton.jointCount() ? jointPart[joint]
                                                                           : Index(BodyPart::kPelvis)));
    }
    if (!valid)
      return Status::Error("mesh '" + prim.name + "': a joint index is outside its skin");
    for (size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
      const uint32_t a = prim.indices[t], b = prim.indices[t + 1], c = prim.indices[t + 2];
      if (a >= prim.positions.size() || b >= prim.positions.size() || c >= prim.positions.size())
        return Status::Error("mesh '" + prim.name + "': a triangle index is out of range");
      model.mesh.triangles.insert(model.mesh.triangles.end(), {base + a, base + b, base + c});
    }
  }
  if (model.mesh.triangles.empty()) return Status::Error("the asset has no skinned triangles");
  IndexPartMesh(&model.mesh);
  return model;
}

void SkinPositions(const SkinModel& model, Span<const glm::mat4> jointGlobal,
                   std::vector<glm::mat4>* skinning, std::vector<glm::vec3>* positionsOut) {
  skinning->resize(model.skinningJoint.size());
  for (size_t j = 0; j < model.skinningJoint.size(); ++j)
    (*skinning)[j] = jointGlobal[model.skinningJoint[j]] * model.inverseBind[j];
  positionsOut->resize(model.bindPosition.size());
  for (size_t i = 0; i < model.bindPosition.size(); ++i) {
    const glm::vec4 p(model.bindPosition[i], 1.0f);
    glm::vec4 sum(0.0f);
    for (int k = 0; k < 4; ++k) {
      const float w = model.weight[i][k];
      if (w != 0.0f) sum += w * ((*skinning)[model.influence[i][k]] * p);
    }
    (*positionsOut)[i] = glm::vec3(sum);
  }
}

const PartMesh& CrudePartMesh() {
  static const PartMesh mesh = MakeCrudePartMesh();
  return mesh;
}

void PoseCrudePartMesh(const PosedSurface& surface, const HumanoidPose& pose, float height,
                       PosedPartMesh* posed) {
  const PartMesh& mesh = CrudePartMesh();
  if (static_cast<int>(posed->positionWorld.size()) != mesh.vertexCount())
    ResizePosedPartMesh(mesh, posed);
  for (int v = 0; v < kTrunkVertexCount; ++v) posed->positionWorld[v] = surface.verticesWorld[v];
  for (int solid = 0; solid < kCrudeSolidCount; ++solid) {
    glm::vec3* first = &posed->positionWorld[kTrunkVertexCount + solid * kCapsuleVertices];
    if (solid < kLimbSegmentCount) {
      const SurfaceCapsule& c = surface.capsules[solid];
      PoseCapsule(c.startWorld, c.endWorld, c.radius, first);
    } else if (solid < kLimbSegmentCount + 2) {
      // The hand: a mitten from the wrist along the hand bone (its canonical +Y) to the fingertip
      // at the default hand length (docs/measurements.md), as thick as the wrist.
      const SurfaceCapsule& c = surface.capsules[Index(kSphereSegment[solid - kLimbSegmentCount])];
      const int hand = Index(solid == kLimbSegmentCount ? HumanBone::kLeftHand : HumanBone::kRightHand);
      const glm::vec3 along = pose.rotationWorld[hand] * glm::vec3(0, 1, 0);
      const float length = std::max(0.0f, kHandLengthShare * height - 2.0f * c.radius);
      PoseCapsule(c.endWorld, c.endWorld + along * length, c.radius, first);
    } else {
      const SurfaceCapsule& c = surface.capsules[Index(kSphereSegment[solid - kLimbSegmentCount])];
      PoseCapsule(c.endWorld, c.endWorld, c.radius, first);
    }
  }
  FinishPosedPartMesh(mesh, posed);
}

Expected<ContactSurface> ContactSurface::Create(const Character& character, const Asset* asset) {
  ContactSurface out;
  out.character_ = &character;
  out.global_.resize(character.skeleton.jointCount());
  bool hasSkin = false;
  if (asset != nullptr)
    for (const MeshPrimitive& prim : asset->meshes)
      hasSkin = hasSkin || (prim.skin >= 0 && !prim.indices.empty());
  if (hasSkin) {
    if (asset->skeleton.jointCount() != character.skeleton.jointCount())
      return Status::Error("the asset's skeleton is not the character's");
    auto model = BuildSkinModel(*asset, &character);
    if (!model.ok()) return model.status();
    out.skin_ = std::move(*model);
    out.isSkin_ = true;
    out.skinning_.resize(out.skin_.skinningJoint.size());
  }
  ResizePosedPartMesh(out.mesh(), &out.posed_);
  return out;
}

Status ContactSurface::Pose(Span<const Transform> local) {
  EGOMAP_RETURN_IF_ERROR(ComputeGlobalMatrices(character_->skeleton, local, global_));
  ComputeHumanoidPose(*character_, global_, &pose_);
  PoseBodySurface(character_->surface, pose_, &surface_);
  if (isSkin_) {
    SkinPositions(skin_, global_, &skinning_, &posed_.positionWorld);
    FinishPosedPartMesh(skin_.mesh, &posed_);
    return Status::Ok();
  }
  PoseCrudePartMesh(surface_, pose_, character_->height, &posed_);
  return Status::Ok();
}

ContactSpot MeasureContactSpot(const ContactSurface& surface, const PartPair& pair) {
  ContactSpot out;
  const int body = pair.body;
  if (!surface.isSkin() || (CrudeSegmentOfPart(body) < 0 && !IsTrunkPart(body))) return out;
  const PartMesh& mesh = surface.mesh();
  const PosedPartMesh& posed = surface.posed();
  if (mesh.partTriangles[body].empty() || mesh.partVertices[pair.effector].empty()) return out;
  // The effector vertex deepest inside the touched part (else the nearest to it), and the
  // touched part's closest point to it.
  float bestSigned = 1e30f;
  glm::vec3 effectorPoint(0.0f), skinPoint(0.0f);
  const std::vector<glm::vec3>& x = posed.positionWorld;
  bool seeded = false;
  glm::vec3 seed(0.0f);  // a point of the part: its distance bounds the nearest (culling)
  for (uint32_t v : mesh.partVertices[pair.effector]) {
    const glm::vec3& p = x[v];
    float nearest = seeded ? glm::length(p - seed) * 1.0001f + 1e-6f : 1e30f;
    glm::vec3 nearestPoint(0.0f), nearestNormal(0.0f);
    bool found = false;
    for (uint32_t t : mesh.partTriangles[body]) {
      const glm::vec4& s = posed.triangleSphereWorld[t];
      if (glm::length(p - glm::vec3(s)) - s.w >= nearest) continue;
      const uint32_t ia = mesh.triangles[3 * t], ib = mesh.triangles[3 * t + 1],
                     ic = mesh.triangles[3 * t + 2];
      const TrianglePoint q = ClosestPointOnTriangle(p, x[ia], x[ib], x[ic]);
      const float d = glm::length(p - q.point);
      if (d >= nearest) continue;
      nearest = d;
      found = true;
      nearestPoint = q.point;
      nearestNormal = q.barycentric.x * posed.normalWorld[ia] +
                      q.barycentric.y * posed.normalWorld[ib] +
                      q.barycentric.z * posed.normalWorld[ic];
    }
    if (!found) continue;
    seeded = true;
    seed = nearestPoint;
    // Inside as MeasurePartPair has it: within the part's box and behind its surface there.
    const bool inBox = BoxDistance(p, posed.partMinWorld[body], posed.partMaxWorld[body]) == 0.0f;
    const float signedDistance =
        inBox && glm::dot(p - nearestPoint, nearestNormal) < 0.0f ? -nearest : nearest;
    if (signedDistance >= bestSigned) continue;
    bestSigned = signedDistance;
    effectorPoint = p;
    skinPoint = nearestPoint;
  }
  if (bestSigned >= 1e30f) return out;
  out.skinOutsideCrude = CrudeDistance(surface.crude(), body, skinPoint);
  out.effectorOutsideCrude = CrudeDistance(surface.crude(), body, effectorPoint);
  return out;
}

void FindSourceContacts(const ContactSurface& source, const SkinContactOptions& options,
                        SkinContactFrame* out) {
  *out = SkinContactFrame();
  out->sourceHeight = source.character().height;
  const PartPairList& pairs = ContactPartPairs();
  for (int k = 0; k < pairs.count; ++k) {
    const PartPair pair = pairs.pairs[k];
    const PartPairDistance d = MeasurePartPair(source.mesh(), source.posed(), pair.effector,
                                               pair.body, options.sourceContactDistance);
    if (d.gap > options.sourceContactDistance) continue;
    SkinContact& c = out->contacts[out->count++];
    c.pair = pair;
    c.sourceGap = d.gap;
    c.sourceDepth = d.depth;
    if (options.contactSpots) c.sourceSpot = MeasureContactSpot(source, pair);
  }
}

void MeasureTargetContacts(const ContactSurface& target, const SkinContactOptions& options,
                           SkinContactFrame* frame) {
  frame->measured = 0;
  frame->kept = 0;
  frame->maxGapShare = 0.0f;
  frame->maxExtraDepth = 0.0f;
  const float height = std::max(1e-6f, target.character().height);
  frame->targetHeight = height;
  for (int k = 0; k < frame->count; ++k) {
    SkinContact& c = frame->contacts[k];
    c.measured = target.HasPart(c.pair.effector) && target.HasPart(c.pair.body);
    c.kept = false;
    if (!c.measured) continue;
    const PartPairDistance d =
        MeasurePartPair(target.mesh(), target.posed(), c.pair.effector, c.pair.body);
    c.targetGap = d.gap;
    c.targetDepth = d.depth;
    c.targetGapShare = d.gap / height;
    c.gapChange = c.targetGapShare - c.sourceGap / std::max(1e-6f, frame->sourceHeight);
    c.kept = d.gap <= options.keptGapShare * height &&
             d.depth <= c.sourceDepth + options.keptExtraDepth;
    c.targetSpot = c.kept || !options.contactSpots ? ContactSpot() : MeasureContactSpot(target, c.pair);
    ++frame->measured;
    frame->kept += c.kept ? 1 : 0;
    frame->maxGapShare = std::max(frame->maxGapShare, d.gap / height);
    frame->maxExtraDepth = std::max(frame->maxExtraDepth, d.depth - c.sourceDepth);
  }
}

Expected<SkinContactEvaluator> SkinContactEvaluator::Create(const Character& source,
                                                           const Asset* sourceAsset,
                                                           const Character& target,
                                                           const Asset* targetAsset,
                                                           const SkinContactOptions& options) {
  auto s = ContactSurface::Create(source, sourceAsset);
  if (!s.ok()) return Status::Error("source skin: " + s.message());
  auto t = ContactSurface::Create(target, targetAsset);
  if (!t.ok()) return Status::Error("target skin: " + t.message());
  SkinContactEvaluator out;
  out.source_ = std::move(*s);
  out.target_ = std::move(*t);
  out.options_ = options;
  return out;
}

Status SkinContactEvaluator::Measure(Span<const Transform> sourceLocal,
                                     Span<const Transform> targetLocal, SkinContactFrame* out) {
  EGOMAP_RETURN_IF_ERROR(source_.Pose(sourceLocal));
  FindSourceContacts(source_, options_, out);
  if (out->count == 0) return Status::Ok();
  EGOMAP_RETURN_IF_ERROR(target_.Pose(targetLocal));
  MeasureTargetContacts(target_, options_, out);
  return Status::Ok();
}

void SkinContactAccumulator::Add(const SkinContactFrame& frame) {
  ++sums_.frames;
  if (frame.count > 0) ++sums_.contactFrames;
  sums_.contacts += frame.count;
  for (int k = 0; k < frame.count; ++k) {
    const SkinContact& c = frame.contacts[k];
    if (!c.measured) continue;
    ++sums_.measured;
    sums_.kept += c.kept ? 1 : 0;
    const float extra = std::max(0.0f, c.targetDepth - c.sourceDepth);
    gapSum_ += c.targetGapShare;
    depthSum_ += extra;
    changeSum_ += std::fabs(c.gapChange);
    sums_.maxGapShare = std::max(sums_.maxGapShare, c.targetGapShare);
    sums_.maxExtraDepth = std::max(sums_.maxExtraDepth, extra);
    const int index = ContactPartPairIndex(c.pair);
    if (index < 0) continue;
    SkinPairSummary& p = sums_.pairs[index];
    ++p.measured;
    p.kept += c.kept ? 1 : 0;
    const bool floating = c.targetGapShare > options_.keptGapShare;
    const bool sinking = c.targetDepth > c.sourceDepth + options_.keptExtraDepth;
    p.floating += floating ? 1 : 0;
    p.sinking += sinking ? 1 : 0;
    const double hs = std::max(1e-6f, frame.sourceHeight), ht = std::max(1e-6f, frame.targetHeight);
    const double surface = c.targetSpot.skinOutsideCrude / ht - c.sourceSpot.skinOutsideCrude / hs;
    const double mapping =
        c.sourceSpot.effectorOutsideCrude / hs - c.targetSpot.effectorOutsideCrude / ht;
    std::array<double, 6>& spot = spotSums_[index];
    if (sinking) {
      spot[0] += surface;
      spot[1] += mapping;
      spot[2] += 1.0;
    } else if (floating) {
      spot[3] += surface;
      spot[4] += mapping;
      spot[5] += 1.0;
    }
    p.maxGapShare = std::max(p.maxGapShare, c.targetGapShare);
    p.maxExtraDepth = std::max(p.maxExtraDepth, extra);
  }
}

SkinContactSummary SkinContactAccumulator::Summary() const {
  SkinContactSummary out = sums_;
  out.contactSpots = options_.contactSpots;
  if (out.measured > 0) {
    out.keptFraction = static_cast<float>(out.kept) / static_cast<float>(out.measured);
    out.meanGapShare = static_cast<float>(gapSum_ / out.measured);
    out.meanExtraDepth = static_cast<float>(depthSum_ / out.measured);
    out.meanAbsGapChange = static_cast<float>(changeSum_ / out.measured);
  }
  for (int k = 0; k < kMaxPartPairs; ++k) {
    SkinPairSummary& p = out.pairs[k];
    const std::array<double, 6>& spot = spotSums_[k];
    if (spot[2] > 0.0) {
      p.sinkingSurfaceShare = static_cast<float>(spot[0] / spot[2]);
      p.sinkingMappingShare = static_cast<float>(spot[1] / spot[2]);
    }
    if (spot[5] > 0.0) {
      p.floatingSurfaceShare = static_cast<float>(spot[3] / spot[5]);
      p.floatingMappingShare = static_cast<float>(spot[4] / spot[5]);
    }
  }
  return out;
}

}  // namespace egomap
